# libFuzzer targets (clang only): cmake -DBML_FUZZ=ON with CC=clang CXX=clang++;
# scripts/fuzz.sh builds and runs them on the seed corpora in corpus/<target>/.
function(bml_add_fuzzer name)
  cmake_parse_arguments(F "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  bml_apply_warnings(fuzz_${name})
endfunction()

bml_add_fuzzer(config LIBS bml::core bml::sensors)
bml_add_fuzzer(npy LIBS bml::core)
bml_add_fuzzer(bvh LIBS bml::bodies)
bml_add_fuzzer(calibration LIBS bml::sensors)

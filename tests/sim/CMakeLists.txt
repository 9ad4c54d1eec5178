bml_add_test(dataset/pcd_io_test.cpp LIBS bml::dataset bml_pcl)
bml_add_test(dataset/exr_io_test.cpp LIBS bml::dataset)
bml_add_test(dataset/kitti_io_test.cpp LIBS bml::dataset)
bml_add_test(generator_test.cpp LIBS bml::sim LABELS integration TIMEOUT 900)
bml_add_test(human_segmenter_test.cpp LIBS bml::sim)
bml_add_test(occlusion_meter_test.cpp LIBS bml::sim LABELS integration TIMEOUT 600)
bml_add_test(world_test.cpp LIBS bml::sim)

# The dataset as another language reads it: generate the regression scenario (with two
# pedestrians and a roof sensor), then read one sequence with numpy alone.
# Debian's interpreter, where python3-numpy is installed (a PATH python3 may be another one).
find_program(BML_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(BML_PYTHON3 AND TARGET bmlicap)
  add_test(NAME sim.python_reads_dataset
           COMMAND sh -c "rm -rf \"$1\" && \"$2\" generate --config \"$3\" --out \"$1\" --set scene.pedestrians.count=2 --set 'rig=[{name: roof, sensor: {model: vlp-16, position_m: [0, 0, 0.3]}}]' && \"$4\" \"$5\" \"$1/seq_000000\""
                   sh ${PROJECT_BINARY_DIR}/test-scratch/python_dataset $<TARGET_FILE:bmlicap>
                   ${PROJECT_SOURCE_DIR}/configs/regression/tiny_walk.yaml ${BML_PYTHON3}
                   ${CMAKE_CURRENT_SOURCE_DIR}/read_dataset.py)
  set_tests_properties(sim.python_reads_dataset PROPERTIES LABELS integration TIMEOUT 600)
endif()

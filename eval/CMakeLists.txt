# eval: metrics, sweeps and reports (library, as [E] lands) and the bmlicap CLI.
# The CLI is one file per subcommand in cli/; each file registers itself
# (BML_CLI_COMMAND), so adding a subcommand is adding a file.
bml_add_module(eval
  SOURCES
    src/metrics.cpp
    src/evaluate.cpp
    src/pipeline.cpp
    src/motion_input.cpp
    src/stage_representation_study.cpp
    src/stage_generate.cpp
    src/stage_train.cpp
    src/stage_evaluate.cpp
    src/evaluate_dataset.cpp
    src/vertex_error.cpp
    src/sweep.cpp
    src/stage_sweep.cpp
    src/stage_report.cpp
    src/report.cpp
    src/report_input.cpp
    src/report_tables.cpp
    src/report_plots.cpp
    src/report_html.cpp
    src/regression.cpp
  PUBLIC_DEPS
    bml::core
    bml::capture
    bml::sim
  PRIVATE_DEPS
    bml::bodies
    bml::dataset
    bml::capture_torch
    TBB::tbb
    nlohmann_json::nlohmann_json)

# The HTML report's page template, style and viewer script, embedded as string constants at build time.
file(GLOB BML_REPORT_ASSETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/assets/*.html
     ${CMAKE_CURRENT_SOURCE_DIR}/assets/*.css ${CMAKE_CURRENT_SOURCE_DIR}/assets/*.js)
set(BML_REPORT_ASSETS_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.hpp)
add_custom_command(
  OUTPUT ${BML_REPORT_ASSETS_HEADER}
  COMMAND ${CMAKE_COMMAND} -DASSET_DIR=${CMAKE_CURRENT_SOURCE_DIR}/assets -DOUT=${BML_REPORT_ASSETS_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/assets/embed.cmake
  DEPENDS ${BML_REPORT_ASSETS} ${CMAKE_CURRENT_SOURCE_DIR}/assets/embed.cmake
  COMMENT "Embedding the report assets"
  VERBATIM)
target_sources(bml_eval PRIVATE ${BML_REPORT_ASSETS_HEADER})
target_include_directories(bml_eval PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

file(GLOB BML_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_executable(bmlicap ${BML_CLI_SOURCES})
target_link_libraries(bmlicap PRIVATE bml::core CLI11::CLI11 TBB::tbb nlohmann_json::nlohmann_json mujoco::mujoco)
# Every module library that is part of this build; the CLI sits on top of all of them.
foreach(lib bml_bodies bml_bodies_torch bml_sensors bml_scenes bml_dataset bml_sim bml_capture
            bml_capture_torch bml_eval)
  if(TARGET ${lib})
    target_link_libraries(bmlicap PRIVATE ${lib})
  endif()
endforeach()
bml_apply_warnings(bmlicap)
set_target_properties(bmlicap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

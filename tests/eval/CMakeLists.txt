# The quickstart test runs the whole closed loop (about 4 min; 15-20 min under ASan).
bml_add_test(cli_test.cpp LIBS bml::core nlohmann_json::nlohmann_json LABELS integration TIMEOUT 900)
add_dependencies(eval_cli_test bmlicap)
bml_add_test(pipeline_test.cpp LIBS bml::eval LABELS integration)
bml_add_test(metrics_test.cpp LIBS bml::eval)
bml_add_test(evaluate_test.cpp LIBS bml::eval bml::bodies bml::core LABELS unit)
bml_add_test(report_test.cpp LIBS bml::eval bml::core nlohmann_json::nlohmann_json LABELS unit)
bml_add_test(report_cli_test.cpp LIBS bml::eval bml::core nlohmann_json::nlohmann_json LABELS integration)
add_dependencies(eval_report_cli_test bmlicap)
target_compile_definitions(eval_report_cli_test PRIVATE BML_BMLICAP="$<TARGET_FILE:bmlicap>")
bml_add_test(sweep_test.cpp LIBS bml::eval bml::capture_torch bml::sim bml::core nlohmann_json::nlohmann_json LABELS integration TIMEOUT 600)
add_dependencies(eval_sweep_test bmlicap)
target_compile_definitions(eval_sweep_test PRIVATE BML_BMLICAP="$<TARGET_FILE:bmlicap>")
bml_add_test(soak_test.cpp LIBS bml::core nlohmann_json::nlohmann_json LABELS slow TIMEOUT 3600)
add_dependencies(eval_soak_test bmlicap)
target_compile_definitions(eval_soak_test PRIVATE BML_BMLICAP="$<TARGET_FILE:bmlicap>")
# The regression scenarios of configs/regression against their goldens (docs/regression.md), plus
# the golden comparison itself. A scenario added or edited relinks the test, which re-lists them.
file(GLOB BML_REGRESSION_SCENARIOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/regression/*.yaml)
bml_add_test(regression_test.cpp LIBS bml::eval bml::core nlohmann_json::nlohmann_json LABELS regression TIMEOUT 600)
add_dependencies(eval_regression_test bmlicap)
target_compile_definitions(eval_regression_test PRIVATE BML_BMLICAP="$<TARGET_FILE:bmlicap>"
                                                        BML_REGRESSION_DIR="${PROJECT_SOURCE_DIR}/configs/regression")
set_property(TARGET eval_regression_test APPEND PROPERTY LINK_DEPENDS ${BML_REGRESSION_SCENARIOS})

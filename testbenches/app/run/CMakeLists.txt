# sehdr run through the binary: CLI errors, outputs, the closed loop, the
# report page, the default probes, the scenario extras.
sehdr_add_test(test_cli SOURCES test_cli_errors.cpp test_cli_outputs.cpp test_loop.cpp test_report_page.cpp test_default_probes.cpp test_scenario_extras.cpp test_plot_vcd_reader.cpp LIBS sehdr_app)
target_compile_definitions(test_cli PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>" SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_cli sehdr)

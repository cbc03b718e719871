# sehdr compare end to end through the binary, and energy_j of every run.
sehdr_add_test(test_compare SOURCES test_compare_cli.cpp test_energy_run.cpp LIBS sehdr_app)
target_compile_definitions(test_compare PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>")
add_dependencies(test_compare sehdr)

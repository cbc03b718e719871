# sehdr spice: netlist writer and raw reader (no ngspice), and the comparison
# against ngspice through the CLI (skipped, saying so, when ngspice is absent).
sehdr_add_test(test_spice_netlist SOURCES test_spice_netlist.cpp LIBS sehdr_app)

sehdr_add_test(test_spice_cli SOURCES test_spice_cli.cpp LIBS sehdr_app)
target_compile_definitions(test_spice_cli PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>")
add_dependencies(test_spice_cli sehdr)

# SystemC modules (models/sc).  test_system: the modules assembled by the
# sehdr_system top (chip against the closed form, VCD and waveform files, TLM
# targets); test_fpga_regs: the FPGA register bank (map, TLM error responses,
# shadow latch, IRQ); test_rc_system: the RC switch model through the system.
sehdr_add_test(test_system
  SOURCES system_harness.cpp test_chip_vs_closed_form.cpp test_vcd.cpp test_vcd_viewer.cpp test_waveform_files.cpp test_tlm_targets.cpp
  LIBS sehdr_app)
target_compile_definitions(test_system PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

if(NOT TARGET sehdr_fpga_regs)
  include(${CMAKE_SOURCE_DIR}/models/sc/fpga_registers.cmake)
endif()
sehdr_add_test(test_fpga_regs
  SOURCES test_fpga_registers.cpp
  LIBS sehdr_fpga_regs
)
# The documentation test checks that docs/models/fpga_registers.md embeds the generated map.
target_compile_definitions(test_fpga_regs PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# The doc table generator: `cmake --build build --target regen-register-doc` rewrites the
# generated block of docs/models/fpga_registers.md from the register map.
add_executable(sehdr-regmap-doc regmap_doc.cpp)
target_link_libraries(sehdr-regmap-doc PRIVATE sehdr_fpga_regs)
add_custom_target(regen-register-doc
  COMMAND ${CMAKE_COMMAND} -E env SYSTEMC_DISABLE_COPYRIGHT_MESSAGE=1 $<TARGET_FILE:sehdr-regmap-doc> --write ${CMAKE_SOURCE_DIR}/docs/models/fpga_registers.md
  COMMENT "Regenerating the register table of docs/models/fpga_registers.md")

# The RC model through the full SystemC system (one simulation per TEST_CASE).
sehdr_add_test(test_rc_system
  SOURCES system_harness.cpp test_rc_system.cpp ${CMAKE_SOURCE_DIR}/testbenches/rc/tone_curve_metric.cpp
  LIBS sehdr_app)
target_include_directories(test_rc_system PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/rc)

# FPGA register bank tests (register map, TLM error responses, shadow latch, IRQ).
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

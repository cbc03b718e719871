# Switch models (models/switches) through the full SystemC system: off-leakage
# between pulses (LeakySwitches) on the paper's pixel and the shared-Va node
# grid, with probes, VCD, analog dumps and the RC pulse model (one simulation
# per TEST_CASE).
sehdr_add_test(test_switches_system
  SOURCES ${CMAKE_SOURCE_DIR}/testbenches/sc/system_harness.cpp test_off_leakage_system.cpp test_open_ahead.cpp
  LIBS sehdr_app)
target_include_directories(test_switches_system PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/sc)

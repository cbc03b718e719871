# Finite switch resistance: kernel tests and benchmark (the redistribution
# command's tests are in testbenches/app).
sehdr_add_test(test_rc
  SOURCES
    test_rc_modal.cpp
    test_rc_pulse.cpp
    test_rc_mismatch.cpp
    test_rc_charge_injection.cpp
    test_rc_testbench.cpp
    test_rc_config.cpp
    test_rc_tone_metric.cpp
  LIBS sehdr_rc)

# The RC model through the full SystemC system (one simulation per TEST_CASE).
sehdr_add_test(test_rc_system
  SOURCES ${CMAKE_SOURCE_DIR}/testbenches/system/system_harness.cpp test_rc_system.cpp
  LIBS sehdr_app)
target_include_directories(test_rc_system PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/system)

target_sources(sehdr-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench_rc.cpp)
target_link_libraries(sehdr-bench PRIVATE sehdr_rc)
target_include_directories(sehdr-bench PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/bench)


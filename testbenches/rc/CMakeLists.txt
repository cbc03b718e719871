# Finite switch resistance: kernel tests and benchmark (the redistribution
# command's tests are in testbenches/app/redistribution).
sehdr_add_test(test_rc
  SOURCES
    test_rc_modal.cpp
    test_rc_pulse.cpp
    test_rc_mismatch.cpp
    test_rc_charge_injection.cpp
    test_rc_testbench.cpp
    test_rc_config.cpp
    test_rc_tone_metric.cpp
    test_off_leakage.cpp
    tone_curve_metric.cpp
  LIBS sehdr_rc TBB::tbb)

target_sources(sehdr-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench_rc.cpp ${CMAKE_CURRENT_SOURCE_DIR}/bench_off_leakage.cpp)
target_link_libraries(sehdr-bench PRIVATE sehdr_rc)
target_include_directories(sehdr-bench PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/bench)


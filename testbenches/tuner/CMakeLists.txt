# Host tuner (plain C++): criteria, metrics, policies; and its benchmark.
sehdr_add_test(test_tuner
  SOURCES
    test_criteria.cpp
    test_hist_kernels.cpp
    test_metrics.cpp
    test_paper_policy.cpp
    test_policy.cpp
    test_search_policies.cpp
    test_tuner_config.cpp
  LIBS sehdr_tuner opencv_imgproc opencv_imgcodecs)

target_sources(sehdr-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench_tuner.cpp)
target_link_libraries(sehdr-bench PRIVATE sehdr_tuner opencv_imgproc)  # calcHist, GaussianBlur: the reference

# The tuner policies in the closed loop, through the real binary: replay of
# every policy, and decisions that do not depend on the ADC resolution.
sehdr_add_test(test_tuner_loop SOURCES test_policy_loop.cpp test_adc_bits.cpp LIBS sehdr_tuner)
target_compile_definitions(test_tuner_loop PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>")
add_dependencies(test_tuner_loop sehdr)

sehdr_add_test(test_kernels SOURCES test_interval_update.cpp test_adc.cpp test_rng.cpp LIBS sehdr_kernels)
target_sources(sehdr-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench_kernels.cpp)
target_link_libraries(sehdr-bench PRIVATE sehdr_kernels)
target_include_directories(sehdr-bench PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/bench)

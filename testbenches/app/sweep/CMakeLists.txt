sehdr_add_test(test_sweep_spec SOURCES test_sweep_spec.cpp LIBS sehdr_app)
target_compile_definitions(test_sweep_spec PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
sehdr_add_test(test_sweep_cli SOURCES test_sweep_cli.cpp LIBS sehdr_app)
target_compile_definitions(test_sweep_cli PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>" SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_sweep_cli sehdr)
sehdr_add_test(test_sweep_startup SOURCES test_sweep_startup.cpp LIBS sehdr_app)  # fork server, start-up cache
target_include_directories(test_sweep_startup PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/sc)
target_compile_definitions(test_sweep_startup PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>" SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_sweep_startup sehdr)
sehdr_add_test(test_heap_for_planes SOURCES test_heap_for_planes.cpp LIBS sehdr_app)  # huge-page heap of forked points

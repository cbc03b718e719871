# Common test main (Catch2 from sc_main; SystemC warnings fail tests).
add_library(sehdr_test_main STATIC common/sc_catch_main.cpp)
target_link_libraries(sehdr_test_main PUBLIC Catch2::Catch2 PkgConfig::SYSTEMC)
target_include_directories(sehdr_test_main PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_compile_definitions(sehdr_test_main PUBLIC SEHDR_SHARED_DIR="${SEHDR_SHARED_DIR}/")

# sehdr_add_test(NAME SOURCES... LIBS ...): one executable, one ctest per TEST_CASE.
function(sehdr_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE sehdr_test_main ${T_LIBS})
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
endfunction()

# Benchmark program: Google Benchmark with a main that also prints the
# ratios measured in the same run (see bench/bench_main.cpp).
add_executable(sehdr-bench bench/bench_main.cpp)
target_link_libraries(sehdr-bench PRIVATE benchmark::benchmark fmt::fmt)
target_link_libraries(sehdr-bench PRIVATE TBB::tbb)  # SEHDR_BENCH_THREADS
set_target_properties(sehdr-bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
# A sanitizer build runs the test suite; its timings mean nothing (build the
# benchmarks there by name if wanted).
if(SEHDR_SANITIZE)
  set_target_properties(sehdr-bench PROPERTIES EXCLUDE_FROM_ALL ON)
endif()

# Every test area is a folder with its own CMakeLists.txt (sorted: a stable order).
file(GLOB test_areas LIST_DIRECTORIES true RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
list(SORT test_areas)
foreach(area ${test_areas})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

target_sources(sehdr-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_closed_loop.cpp)
target_sources(sehdr-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_sweep.cpp)  # sweeps
target_link_libraries(sehdr-bench PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(sehdr-bench PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>")
add_dependencies(sehdr-bench sehdr)

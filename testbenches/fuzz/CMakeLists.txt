# libFuzzer targets (-DSEHDR_FUZZ=ON, clang; docs/reliability.md "Fuzzing").
# ctest runs each for SEHDR_FUZZ_SECONDS from its seed corpus (in the repo) and
# the corpus it grew before (in the build tree); any finding fails the test.
if(NOT SEHDR_FUZZ)
  return()
endif()
set(SEHDR_FUZZ_SECONDS 20 CACHE STRING "seconds each fuzz target runs under ctest")
# A fixed seed keeps the CI run reproducible (fuzz longer, or with other seeds, by hand).
set(SEHDR_FUZZ_SEED 1 CACHE STRING "libFuzzer -seed of the ctest runs")

# Coverage feedback from the code under attack: the parsers and their checks.
foreach(lib sehdr_config sehdr_stimuli)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# sehdr_fuzz_target(NAME LIBS... SEEDS dir...)
function(sehdr_fuzz_target name)
  cmake_parse_arguments(F "" "" "LIBS;SEEDS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(grown ${CMAKE_BINARY_DIR}/fuzz/corpus-${name})
  file(MAKE_DIRECTORY ${grown})
  add_test(NAME fuzz:${name}
    COMMAND ${name} -seed=${SEHDR_FUZZ_SEED} -max_total_time=${SEHDR_FUZZ_SECONDS} -timeout=60 -rss_limit_mb=3072
            -print_final_stats=1 -artifact_prefix=${CMAKE_BINARY_DIR}/fuzz/${name}- ${grown} ${F_SEEDS})
  set_tests_properties(fuzz:${name} PROPERTIES TIMEOUT 600 LABELS fuzz)
endfunction()

set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
sehdr_fuzz_target(fuzz_config LIBS sehdr_app
  SEEDS ${corpus}/config ${CMAKE_SOURCE_DIR}/stimuli/configs ${CMAKE_SOURCE_DIR}/stimuli/scenarios
        ${CMAKE_SOURCE_DIR}/stimuli/presets)
sehdr_fuzz_target(fuzz_scene_header LIBS sehdr_stimuli SEEDS ${corpus}/scene)
sehdr_fuzz_target(fuzz_scene_file LIBS sehdr_stimuli SEEDS ${corpus}/scene)

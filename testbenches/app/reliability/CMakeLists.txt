# Reliability: hostile and careless input, atomic outputs, interrupts, bounded resources.
sehdr_add_test(test_reliability
  SOURCES reliability_support.cpp test_outputs_atomic.cpp test_outputs_commands.cpp test_signals.cpp test_bad_input.cpp test_injection.cpp test_fuzz.cpp test_limits_messages.cpp test_sweep_input.cpp
  LIBS sehdr_app)
target_compile_definitions(test_reliability PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>" SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_reliability sehdr)

# Memory flat in the frame count (docs/reliability.md): 20 000 frames, resident
# set growth under 5 MB.  Not in a sanitizer build: there the resident set holds
# ASan's quarantine of freed blocks and its shadow memory, which grow by design,
# so it would not measure the program (LeakSanitizer checks leaks there instead).
if(NOT SEHDR_SANITIZE)
  add_test(NAME soak:memory_flat_over_20000_frames
           COMMAND python3 ${CMAKE_SOURCE_DIR}/scripts/soak_memory.py $<TARGET_FILE:sehdr> --frames 20000 --limit-mb 5)
  set_tests_properties(soak:memory_flat_over_20000_frames PROPERTIES TIMEOUT 900 LABELS soak)
endif()

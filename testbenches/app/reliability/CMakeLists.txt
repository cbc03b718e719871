# Reliability: hostile and careless input, atomic outputs, interrupts, bounded resources.
sehdr_add_test(test_reliability
  SOURCES reliability_support.cpp test_outputs_atomic.cpp test_outputs_commands.cpp test_signals.cpp test_bad_input.cpp test_injection.cpp test_fuzz.cpp test_limits_messages.cpp
  LIBS sehdr_app)
target_compile_definitions(test_reliability PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>" SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_dependencies(test_reliability sehdr)

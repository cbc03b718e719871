# Pixel architectures: the node maps and the area estimate (plain C++), and the
# shared-Va pixel through the whole SystemC system (one simulation per TEST_CASE).
sehdr_add_test(test_pixel SOURCES test_pixel_architecture.cpp LIBS sehdr_pixel)

sehdr_add_test(test_shared_va_system
  SOURCES ${CMAKE_SOURCE_DIR}/testbenches/sc/system_harness.cpp test_shared_va_system.cpp
  LIBS sehdr_app)
target_include_directories(test_shared_va_system PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/sc)

# The shared-Va pixel with noise, mismatch and finite-RC switches on the array itself.
sehdr_add_test(test_shared_va_effects SOURCES test_shared_va_effects.cpp LIBS sehdr_app sehdr_noise)

# The shared-Va pixel's dumps and the area figure of every architecture, through the binary.
sehdr_add_test(test_pixel_area_outputs SOURCES test_pixel_area_outputs.cpp LIBS sehdr_app)
target_compile_definitions(test_pixel_area_outputs PRIVATE SEHDR_BINARY="$<TARGET_FILE:sehdr>")
add_dependencies(test_pixel_area_outputs sehdr)

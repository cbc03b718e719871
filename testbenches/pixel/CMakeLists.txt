# Pixel architectures: the node maps and the area estimate (plain C++), and the
# shared-Va pixel through the whole SystemC system (one simulation per TEST_CASE).
sehdr_add_test(test_pixel SOURCES test_pixel_architecture.cpp LIBS sehdr_pixel)

sehdr_add_test(test_shared_va_system
  SOURCES ${CMAKE_SOURCE_DIR}/testbenches/sc/system_harness.cpp test_shared_va_system.cpp
  LIBS sehdr_app)
target_include_directories(test_shared_va_system PRIVATE ${CMAKE_SOURCE_DIR}/testbenches/sc)

# The shared-Va pixel with noise, mismatch and finite-RC switches on the array itself.
sehdr_add_test(test_shared_va_effects SOURCES test_shared_va_effects.cpp LIBS sehdr_app sehdr_noise)

sehdr_add_test(test_noise
  SOURCES test_noise_model.cpp test_noise_array.cpp test_emva_analysis.cpp
  LIBS sehdr_app sehdr_noise)
target_compile_definitions(test_noise PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

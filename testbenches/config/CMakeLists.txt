sehdr_add_test(test_config SOURCES test_registry.cpp test_core_validation.cpp test_c_a_rule.cpp
  LIBS sehdr_config sehdr_kernels nlohmann_json::nlohmann_json)

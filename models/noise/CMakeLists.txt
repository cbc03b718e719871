# Noise and mismatch models and the EMVA 1288 analysis (plain C++: no SystemC;
# kernels/frame_effects.hpp is header-only).  `sehdr characterize` is an application
# (app/characterize_*).
add_library(sehdr_noise STATIC noise_config.cpp noise_model.cpp emva_analysis.cpp emva_quantization.cpp)
target_include_directories(sehdr_noise PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_noise PUBLIC sehdr_config opencv_core TBB::tbb fmt::fmt)

# Noise and mismatch models (plain C++: kernels/frame_effects.hpp is header-only)
# and the EMVA 1288 characterization testbench (`sehdr characterize`).
file(READ ${CMAKE_SOURCE_DIR}/stimuli/presets/prototype.yaml SEHDR_PROTOTYPE_YAML)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/stimuli/presets/prototype.yaml)
configure_file(presets_embed.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/presets_embed.cpp @ONLY)

add_library(sehdr_noise STATIC noise_config.cpp noise_model.cpp)
target_include_directories(sehdr_noise PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_noise PUBLIC sehdr_config opencv_core TBB::tbb fmt::fmt)

# sehdr_app is defined after this directory: target names resolve at generate time.
add_library(sehdr_characterize STATIC characterize.cpp emva_analysis.cpp emva_quantization.cpp ${CMAKE_CURRENT_BINARY_DIR}/presets_embed.cpp)
target_link_libraries(sehdr_characterize PUBLIC sehdr_app sehdr_noise opencv_imgcodecs nlohmann_json::nlohmann_json)
target_compile_definitions(sehdr_characterize PRIVATE SEHDR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

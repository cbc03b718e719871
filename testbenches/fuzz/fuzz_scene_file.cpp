// libFuzzer target: a scene file through load_scene_file (header check, then
// the OpenCV decoder, then the linear-luminance checks). Input: the file's
// bytes. Must end in a plane within the scene limit or a config::ConfigError.
#include "config/param_registry.hpp"
#include "stimuli/image_header.hpp"
#include "stimuli/scene_file.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace {
const std::string& scratch()
{
    static const std::string p = "/tmp/sehdr-fuzz-scene-" + std::to_string(::getpid());
    // Registered after p is built, so it runs before p is destroyed: no file is
    // left behind by a run that ends normally (a crash keeps it, next to the artifact).
    static const int cleanup = std::atexit([] { std::remove(scratch().c_str()); });
    (void)cleanup;
    return p;
}
// OpenEXR on, as sehdr does; OpenCV's own pixel limit lower than sehdr's (2^25), so
// that inputs declaring a large valid image cost a header read, not a decode.
const int init = [] {
    return setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0) + setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "1048576", 1);
}();
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    (void)init;
    if (size > (1u << 20)) return 0;
    FILE* f = std::fopen(scratch().c_str(), "wb");
    if (!f) std::abort();
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        const auto plane = sehdr::stimuli::load_scene_file(scratch(), "scene.file");
        if (plane.empty() || plane.total() > std::size_t(sehdr::stimuli::max_scene_pixels)) std::abort();
    } catch (const sehdr::config::ConfigError&) {}
    return 0;
}

// libFuzzer target: the scene-file header parsers (PNG, Radiance, TIFF,
// OpenEXR), which run before any decoder to refuse a huge declared image.
// Input: the file's bytes. The parser reads at most a bounded header and
// either declines (nullopt) or returns the declared size and channels.
#include "stimuli/image_header.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace {
const std::string& scratch()
{
    static const std::string p = "/tmp/sehdr-fuzz-header-" + std::to_string(::getpid());
    // Registered after p is built, so it runs before p is destroyed: no file is
    // left behind by a run that ends normally (a crash keeps it, next to the artifact).
    static const int cleanup = std::atexit([] { std::remove(scratch().c_str()); });
    (void)cleanup;
    return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size > (1u << 20)) return 0;
    FILE* f = std::fopen(scratch().c_str(), "wb");
    if (!f) std::abort();
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    if (const auto d = sehdr::stimuli::read_image_dims(scratch())) {
        // A TIFF tag or a PNG field is at most 32 bits; an OpenEXR box spans at most 2^32.
        if (d->width > (1LL << 33) || d->height > (1LL << 33) || d->width < -(1LL << 33) || d->height < -(1LL << 33))
            std::abort();
        if (d->channels < 0 || d->channels > 65535 || d->channel_names.size() > 8 * 34 + 8) std::abort();
    }
    return 0;
}

// Image dimensions read from a file's header, before any decoding, so that a
// small file declaring a huge image is refused before it is allocated.
#pragma once

#include <optional>
#include <string>

namespace sehdr::stimuli {

struct ImageDims {
    long long width = 0, height = 0;
    std::string format;  // "PNG", "Radiance HDR", "TIFF", "OpenEXR"
    // Samples per pixel the file declares (0 = not read) and what they are
    // ("grey + alpha", "R, G, B, A"): a decoder may expand them (OpenCV reads a
    // grey + alpha PNG as 4 channels), so messages quote the file's own count.
    int channels = 0;
    std::string channel_names;
};

// Width, height and channels declared by a PNG, Radiance .hdr, TIFF or OpenEXR header;
// nullopt for other formats or an unreadable header (the decoder reports those).
std::optional<ImageDims> read_image_dims(const std::string& path);

// Largest scene accepted (pixels): a decoded colour scene costs about 40 bytes
// per pixel while it is converted to luminance.
constexpr long long max_scene_pixels = 1LL << 25;  // 33.5 M: 8K UHD
// Largest total of pixels a file sequence keeps decoded (8 bytes each: 1 GiB).
constexpr long long max_sequence_pixels = 1LL << 27;

}  // namespace sehdr::stimuli

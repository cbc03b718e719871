#include "stimuli/image_header.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace sehdr::stimuli {

namespace {

ImageDims make_dims(long long w, long long h, const char* format, int channels = 0, const char* names = "")
{
    ImageDims d;
    d.width = w, d.height = h, d.format = format, d.channels = channels, d.channel_names = names;
    return d;
}

std::uint32_t be32(const unsigned char* p) { return (std::uint32_t(p[0]) << 24) | (p[1] << 16) | (p[2] << 8) | p[3]; }

std::optional<ImageDims> png(const std::vector<unsigned char>& h)
{
    // Signature, then the IHDR chunk: length, "IHDR", width, height (big-endian).
    if (h.size() < 24 || std::memcmp(h.data() + 12, "IHDR", 4) != 0) return std::nullopt;
    ImageDims d = make_dims(be32(h.data() + 16), be32(h.data() + 20), "PNG");
    if (h.size() >= 26) {
        // Colour type (after bit depth): 0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGB + alpha.
        switch (h[25]) {
        case 0: d.channels = 1, d.channel_names = "grey"; break;
        case 2: d.channels = 3, d.channel_names = "RGB"; break;
        case 3: d.channels = 1, d.channel_names = "palette index"; break;
        case 4: d.channels = 2, d.channel_names = "grey + alpha"; break;
        case 6: d.channels = 4, d.channel_names = "RGB + alpha"; break;
        default: break;
        }
    }
    return d;
}

std::optional<ImageDims> radiance(std::ifstream& in)
{
    // Header lines up to an empty line, then the resolution line "-Y H +X W" (or a variant).
    std::string line;
    for (int i = 0; i < 256 && std::getline(in, line); ++i) {
        if (!line.empty()) continue;
        if (!std::getline(in, line)) return std::nullopt;
        char a[3] = {}, b[3] = {};
        long long n1 = 0, n2 = 0;
        if (std::sscanf(line.c_str(), "%2s %lld %2s %lld", a, &n1, b, &n2) != 4) return std::nullopt;
        const bool y_first = a[1] == 'Y';
        // A number too long for 64 bits comes back saturated: hold both to ±2^32, far above any
        // pixel limit, so that the size check refuses the file instead of seeing a wrapped value.
        n1 = std::clamp(n1, -(1LL << 32), 1LL << 32);
        n2 = std::clamp(n2, -(1LL << 32), 1LL << 32);
        return make_dims(y_first ? n2 : n1, y_first ? n1 : n2, "Radiance HDR", 3, "RGB");
    }
    return std::nullopt;
}

std::optional<ImageDims> tiff(std::ifstream& in, const std::vector<unsigned char>& h)
{
    const bool le = h[0] == 'I';
    const auto u16 = [le](const unsigned char* p) {
        return le ? std::uint32_t(p[0] | (p[1] << 8)) : std::uint32_t((p[0] << 8) | p[1]);
    };
    const auto u32 = [le](const unsigned char* p) {
        return le ? std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) |
                        (std::uint32_t(p[3]) << 24)
                  : be32(p);
    };
    if (u16(h.data() + 2) != 42) return std::nullopt;  // BigTIFF (43): left to the decoder
    in.clear();
    in.seekg(u32(h.data() + 4));
    unsigned char cnt[2];
    if (!in.read(reinterpret_cast<char*>(cnt), 2)) return std::nullopt;
    const std::uint32_t n = u16(cnt);
    long long w = -1, ht = -1, samples = 1, extra = 0;  // SamplesPerPixel defaults to 1
    for (std::uint32_t i = 0; i < n && i < 4096; ++i) {
        unsigned char e[12];
        if (!in.read(reinterpret_cast<char*>(e), 12)) return std::nullopt;
        const std::uint32_t tag = u16(e), type = u16(e + 2);
        const std::uint32_t v = type == 3 ? u16(e + 8) : u32(e + 8);  // SHORT or LONG
        if (tag == 256) w = v;
        if (tag == 257) ht = v;
        if (tag == 277) samples = v;         // SamplesPerPixel
        if (tag == 338) extra = u32(e + 4);  // ExtraSamples: its count (alpha or unspecified)
    }
    if (w < 0 || ht < 0) return std::nullopt;
    ImageDims d = make_dims(w, ht, "TIFF");
    if (samples >= 1 && samples <= 65535) {
        d.channels = int(samples);
        const long long colour = samples - std::min(extra, samples);
        d.channel_names = (colour == 1   ? "grey"
                           : colour == 3 ? "RGB"
                                         : std::to_string(colour) + " colour") +
                          (extra > 0 ? " + " + std::to_string(std::min(extra, samples)) + " extra" : std::string());
    }
    return d;
}

std::optional<ImageDims> exr(std::ifstream& in)
{
    // After magic and version: attributes "name\0type\0" int32 size, value; ends with an empty name.
    in.clear();
    in.seekg(8);
    std::optional<ImageDims> dims;
    int channels = 0;
    std::string names;
    for (int i = 0; i < 1024; ++i) {
        std::string name, type;
        if (!std::getline(in, name, '\0') || name.empty()) break;  // end of the header
        if (!std::getline(in, type, '\0')) break;
        unsigned char sz[4];
        if (!in.read(reinterpret_cast<char*>(sz), 4)) break;
        const std::uint32_t size = std::uint32_t(sz[0]) | (sz[1] << 8) | (sz[2] << 16) | (std::uint32_t(sz[3]) << 24);
        if (size > (1u << 24)) break;
        if (name == "dataWindow" && type == "box2i" && size == 16) {
            std::int32_t b[4];
            if (!in.read(reinterpret_cast<char*>(b), 16)) break;  // little-endian host
            dims = make_dims((long long)b[2] - b[0] + 1, (long long)b[3] - b[1] + 1, "OpenEXR");
            continue;
        }
        if (name == "channels" && type == "chlist") {
            // Entries "name\0" + 16 bytes (type, pLinear, reserved, x/y sampling), then "\0".
            std::string body(size, '\0');
            if (!in.read(body.data(), std::streamsize(size))) break;
            std::size_t at = 0;
            while (at < body.size() && body[at] != '\0') {
                const std::size_t end = body.find('\0', at);
                if (end == std::string::npos || end + 17 > body.size()) break;
                if (channels < 8)
                    names += (channels ? ", " : "") + body.substr(at, std::min<std::size_t>(end - at, 32));
                if (channels == 8) names += ", ...";
                ++channels;
                at = end + 17;
            }
            continue;
        }
        in.seekg(size, std::ios::cur);
    }
    if (dims && channels > 0) dims->channels = channels, dims->channel_names = names;
    return dims;
}

}  // namespace

std::optional<ImageDims> read_image_dims(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    std::vector<unsigned char> h(32);
    if (!in.read(reinterpret_cast<char*>(h.data()), std::streamsize(h.size()))) {
        h.resize(std::size_t(in.gcount()));
        if (h.size() < 8) return std::nullopt;
    }
    if (h.size() >= 8 && std::memcmp(h.data(), "\x89PNG\r\n\x1a\n", 8) == 0) return png(h);
    if (h.size() >= 8 && (std::memcmp(h.data(), "II", 2) == 0 || std::memcmp(h.data(), "MM", 2) == 0))
        return tiff(in, h);
    if (h.size() >= 4 && std::memcmp(h.data(), "\x76\x2f\x31\x01", 4) == 0) return exr(in);
    if (h.size() >= 2 && h[0] == '#' && h[1] == '?') {
        in.clear();
        in.seekg(0);
        return radiance(in);
    }
    return std::nullopt;
}

}  // namespace sehdr::stimuli

// A start-up cache for the products of a run's start that are pure functions
// of their inputs but cost more than the rest of a short run's start: the
// generated builtin scene and the default probe choice (two closed-form frames
// of the whole array).  A sweep gives its points one (DIR/cache/); many points
// share a scene and often the probe choice, which are then computed once.
//
// Exactness: an entry is found by a hash of its key, and used only when the key
// stored in the entry equals the key asked for, byte for byte.  The key names
// every input (values as exact hexadecimal floats, planes by two independent
// 64-bit hashes of their bytes) and the program's build id, so a rebuilt sehdr
// never reads an older build's entries.  The payload is the product's exact
// bytes: a run with a cache writes the same outputs as one without.  Writes
// are atomic (a temporary file and a rename), so concurrent points are safe.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

namespace sehdr::app {

class StartupCache {
public:
    // An empty dir, a missing directory or a program without a build id: disabled.
    explicit StartupCache(const std::filesystem::path& dir);
    bool enabled() const { return !dir_.empty(); }

    std::optional<std::string> get(const std::string& key) const;
    // The payload read straight into the buffer alloc(size) returns (nullptr: refuse); false on a miss.
    bool get_into(const std::string& key, const std::function<char*(std::size_t)>& alloc) const;
    void put(const std::string& key, const std::string& payload) const;  // best effort: a failure is a miss later

private:
    std::filesystem::path file_for(const std::string& key) const;
    std::filesystem::path dir_;
    std::string build_id_;
};

// Exact text of a double (hexadecimal float), for keys.
std::string key_real(double v);
// Two independent 64-bit hashes of a plane's size, type and bytes, as text.
std::string key_plane(const cv::Mat& m);

// Process-wide cache of `sehdr run --start-cache DIR` (disabled when not given).
const StartupCache& startup_cache();
void set_startup_cache_dir(const std::filesystem::path& dir);

}  // namespace sehdr::app

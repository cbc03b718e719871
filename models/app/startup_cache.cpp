#include "app/startup_cache.hpp"

#include "app/subprocess.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <link.h>
#include <memory>
#include <sys/stat.h>
#include <system_error>
#include <unistd.h>
#include <utility>

namespace fs = std::filesystem;

namespace sehdr::app {

namespace {

constexpr const char* kMagic = "sehdr-startup-cache 1\n";

// The GNU build id of the main program (a hash of its contents, written by the linker).
std::string program_build_id()
{
    std::string id;
    dl_iterate_phdr(
        [](dl_phdr_info* info, std::size_t, void* out) -> int {
            for (int i = 0; i < info->dlpi_phnum; ++i) {
                const auto& ph = info->dlpi_phdr[i];
                if (ph.p_type != PT_NOTE) continue;
                // NOLINTNEXTLINE(performance-no-int-to-ptr): the loader gives the segment as an address
                const char* p = reinterpret_cast<const char*>(info->dlpi_addr + ph.p_vaddr);
                const char* end = p + ph.p_memsz;
                while (p + sizeof(ElfW(Nhdr)) <= end) {
                    const auto* n = reinterpret_cast<const ElfW(Nhdr)*>(p);
                    const char* name = p + sizeof(ElfW(Nhdr));
                    const char* desc = name + ((n->n_namesz + 3) & ~3u);
                    if (n->n_type == NT_GNU_BUILD_ID && n->n_namesz == 4 && std::memcmp(name, "GNU", 4) == 0) {
                        auto& s = *static_cast<std::string*>(out);
                        for (unsigned k = 0; k < n->n_descsz; ++k)
                            s += fmt::format("{:02x}", static_cast<unsigned char>(desc[k]));
                        return 1;
                    }
                    p = desc + ((n->n_descsz + 3) & ~3u);
                }
            }
            return 1;  // the first object is the main program: stop either way
        },
        &id);
    return id;
}

// FNV-1a over 64-bit words with a final avalanche, seeded: two seeds, two hashes.
constexpr std::uint64_t kFnvBasis = 1469598103934665603ull, kFnvPrime = 1099511628211ull;

inline void word_step(std::uint64_t& h, std::uint64_t w)
{
    h = (h ^ w) * kFnvPrime;
    h ^= h >> 29;
}

inline void byte_step(std::uint64_t& h, unsigned char c) { h = (h ^ c) * kFnvPrime; }

inline std::uint64_t avalanche(std::uint64_t h)
{
    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    return h;
}

std::uint64_t hash_bytes(const unsigned char* p, std::size_t n, std::uint64_t seed)
{
    std::uint64_t h = kFnvBasis ^ seed;
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + i, 8);
        word_step(h, w);
    }
    for (; i < n; ++i) byte_step(h, p[i]);
    return avalanche(h);
}

// hash_bytes with two seeds in one pass over the bytes (two independent
// multiply chains interleaved: a plane's key costs one pass, not two).
std::pair<std::uint64_t, std::uint64_t> hash_bytes_2(const unsigned char* p, std::size_t n, std::uint64_t seed_a,
                                                     std::uint64_t seed_b)
{
    std::uint64_t a = kFnvBasis ^ seed_a, b = kFnvBasis ^ seed_b;
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        std::uint64_t w;
        std::memcpy(&w, p + i, 8);
        word_step(a, w);
        word_step(b, w);
    }
    for (; i < n; ++i) {
        byte_step(a, p[i]);
        byte_step(b, p[i]);
    }
    return {avalanche(a), avalanche(b)};
}

std::uint64_t hash_text(const std::string& s, std::uint64_t seed)
{
    return hash_bytes(reinterpret_cast<const unsigned char*>(s.data()), s.size(), seed);
}

std::unique_ptr<StartupCache>& global()
{
    static std::unique_ptr<StartupCache> c = std::make_unique<StartupCache>(fs::path());
    return c;
}

}  // namespace

StartupCache::StartupCache(const fs::path& dir)
{
    if (dir.empty()) return;
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return;
    build_id_ = program_build_id();
    if (build_id_.empty()) return;
    dir_ = dir;
}

fs::path StartupCache::file_for(const std::string& key) const
{
    return dir_ / fmt::format("{:016x}.bin", hash_text(build_id_ + "\n" + key, 0x5eed));
}

bool StartupCache::get_into(const std::string& key, const std::function<char*(std::size_t)>& alloc) const
{
    if (!enabled()) return false;
    const int fd = ::open(file_for(key).c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    bool ok = false;
    struct stat st {};
    const std::string head = std::string(kMagic) + build_id_ + "\n" + key + '\0';
    if (::fstat(fd, &st) == 0 && std::size_t(st.st_size) >= head.size()) {
        std::string got(head.size(), '\0');
        if (read_full(fd, got.data(), got.size()) && got == head) {
            const std::size_t n = std::size_t(st.st_size) - head.size();
            char* dst = alloc(n);
            ok = dst != nullptr && read_full(fd, dst, n);
        }
    }
    ::close(fd);
    return ok;
}

std::optional<std::string> StartupCache::get(const std::string& key) const
{
    std::string out;
    if (!get_into(key, [&](std::size_t n) {
            out.resize(n);
            return out.data();
        }))
        return std::nullopt;
    return out;
}

void StartupCache::put(const std::string& key, const std::string& payload) const
{
    if (!enabled()) return;
    const fs::path target = file_for(key);
    const fs::path tmp = dir_ / fmt::format(".{}.tmp-{}", target.filename().string(), ::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << kMagic << build_id_ << "\n" << key << '\0';
        out.write(payload.data(), std::streamsize(payload.size()));
        out.close();
        std::error_code ec;
        if (!out) {
            fs::remove(tmp, ec);
            return;
        }
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) fs::remove(tmp, ec);
}

std::string key_real(double v) { return fmt::format("{:a}", v); }

std::string key_plane(const cv::Mat& m)
{
    cv::Mat c = m.isContinuous() ? m : m.clone();
    const auto* p = c.data;
    const std::size_t n = c.total() * c.elemSize();
    const auto [h1, h2] = hash_bytes_2(p, n, 1, 2);  // = hash_bytes(p, n, 1), hash_bytes(p, n, 2)
    return fmt::format("{}x{}:{}:{:016x}{:016x}", c.rows, c.cols, c.type(), h1, h2);
}

const StartupCache& startup_cache() { return *global(); }

void set_startup_cache_dir(const fs::path& dir) { global() = std::make_unique<StartupCache>(dir); }

}  // namespace sehdr::app

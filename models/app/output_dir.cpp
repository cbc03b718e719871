#include "app/output_dir.hpp"

#include "app/interrupts.hpp"
#include "config/param_registry.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <initializer_list>
#include <stdexcept>
#include <system_error>
#include <unistd.h>

namespace fs = std::filesystem;

namespace sehdr::app {

using config::ConfigError;

namespace {

// Room left in a name for the staging suffix ".partial-PID" and the leading dot.
constexpr std::size_t staging_overhead = 1 + 9 + 10;

std::string strip_trailing_slashes(std::string s)
{
    while (s.size() > 1 && s.back() == '/') s.pop_back();
    return s;
}

// Absolute, with "." and ".." and symbolic links of the existing part resolved.
fs::path resolve(const std::string& text)
{
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(text), ec);
    if (ec) p = fs::absolute(text).lexically_normal();
    const std::string s = strip_trailing_slashes(p.string());
    return fs::path(s);
}

// Creates the missing ancestors of `dir` (and `dir`), recording which were new.
void create_parents(const fs::path& dir, std::vector<fs::path>& created, const std::string& option,
                    const std::string& shown)
{
    std::vector<fs::path> missing;
    std::error_code ec;
    for (fs::path p = dir; !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
        missing.push_back(p);
        if (p == p.parent_path()) break;
    }
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
        if (!fs::create_directory(*it, ec) && ec)
            throw ConfigError(fmt::format("{} {}: cannot create {}: {}", option, shown, it->string(), ec.message()));
        created.push_back(*it);
    }
    if (!fs::is_directory(dir, ec))
        throw ConfigError(fmt::format("{} {}: {} is not a directory", option, shown, dir.string()));
    if (access(dir.c_str(), W_OK | X_OK) != 0)
        throw ConfigError(
            fmt::format("{} {}: cannot write in {} ({})", option, shown, dir.string(), std::strerror(errno)));
}

void remove_created(std::vector<fs::path>& created)
{
    std::error_code ec;
    for (auto it = created.rbegin(); it != created.rend(); ++it) fs::remove(*it, ec);  // only if empty
    created.clear();
}

bool process_gone(long pid)
{
    if (pid <= 0 || pid > INT_MAX) return true;
    return ::kill(pid_t(pid), 0) != 0 && errno == ESRCH;
}

}  // namespace

void check_name_length(const fs::path& p, const std::string& option)
{
    const std::string name = p.filename().string();
    const long max =
        pathconf(p.has_parent_path() && fs::exists(p.parent_path()) ? p.parent_path().c_str() : "/", _PC_NAME_MAX);
    const std::size_t limit = (max > 0 ? std::size_t(max) : 255) - staging_overhead;
    if (name.size() > limit)
        throw ConfigError(fmt::format("{} {}...: name of {} bytes is too long (at most {} bytes: the file system's "
                                      "limit less room for the staging suffix)",
                                      option, name.substr(0, 40), name.size(), limit));
}

int sweep_stale_staging(const fs::path& dir)
{
    int removed = 0;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string n = it->path().filename().string();
        if (n.size() < 2 || n[0] != '.') continue;
        for (const char* tag : {".partial-", ".old-"}) {
            const auto at = n.rfind(tag);
            if (at == std::string::npos || at == 0) continue;
            const std::string digits = n.substr(at + std::strlen(tag));
            if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 10)
                continue;
            if (!process_gone(std::stol(digits))) continue;
            std::error_code rec;
            fs::remove_all(it->path(), rec);
            if (!rec) ++removed;
        }
    }
    return removed;
}

OutputDir::OutputDir(const fs::path& target, const std::string& option)
{
    const std::string text = target.string();
    if (text.empty()) throw ConfigError(fmt::format("{}: empty path (give a directory)", option));
    target_ = resolve(text);
    if (target_ == target_.root_path() || target_.filename().empty())
        throw ConfigError(fmt::format("{} {}: refusing to replace the root directory", option, text));
    std::error_code ec;
    const fs::path cwd = fs::current_path(ec);
    if (!ec) {
        const auto rel = cwd.lexically_relative(target_);
        if (!rel.empty() && *rel.begin() != "..")
            throw ConfigError(fmt::format("{} {}: is the current directory or contains it; give a directory to "
                                          "(re)create as a whole",
                                          option, text));
    }
    check_name_length(target_, option);
    if (fs::exists(target_, ec)) {
        if (!fs::is_directory(target_, ec))
            throw ConfigError(fmt::format("{} {}: exists and is not a directory", option, text));
        // Write bits cleared is the owner's "do not overwrite", also for root (whom access() lets through).
        if (access(target_.c_str(), W_OK | X_OK) != 0 ||
            (fs::status(target_, ec).permissions() &
             (fs::perms::owner_write | fs::perms::group_write | fs::perms::others_write)) == fs::perms::none)
            throw ConfigError(fmt::format("{} {}: output directory is read-only (no write permission)", option, text));
    }
    const fs::path parent = target_.parent_path();
    create_parents(parent, created_parents_, option, text);
    sweep_stale_staging(parent);
    staging_ = parent / fmt::format(".{}.partial-{}", target_.filename().string(), ::getpid());
    cleanup_id_ = remove_on_interrupt(staging_);
    fs::remove_all(staging_, ec);
    if (!fs::create_directory(staging_, ec)) {
        forget_on_interrupt(cleanup_id_);
        remove_created(created_parents_);
        throw ConfigError(
            fmt::format("{} {}: output directory is not writable ({})", option, text, ec ? ec.message() : "exists"));
    }
}

OutputDir::~OutputDir()
{
    if (committed_) return;
    std::error_code ec;
    for (auto& e : externals_) {
        fs::remove(e.staged, ec);
        forget_on_interrupt(e.cleanup_id);
    }
    fs::remove_all(staging_, ec);
    forget_on_interrupt(cleanup_id_);
    remove_created(created_parents_);
}

fs::path OutputDir::path(const std::string& relative) const
{
    fs::path p = staging_ / relative;
    // Under the interrupt lock: once an interrupt has removed the staging
    // folder (holding the lock until the process exits), nothing re-creates it.
    InterruptGuard hold;
    fs::create_directories(p.parent_path());
    return p;
}

fs::path OutputDir::stage_file(const fs::path& final_path, const std::string& option)
{
    const std::string text = final_path.string();
    if (text.empty()) throw ConfigError(fmt::format("{}: empty file name", option));
    if (text.back() == '/') throw ConfigError(fmt::format("{} {}: names a directory; give a file name", option, text));
    const fs::path abs = final_path.is_absolute() ? final_path : target_ / final_path;
    const fs::path norm = resolve(abs.string());
    const std::string leaf = abs.lexically_normal().filename().string();
    std::error_code ec;
    if (leaf.empty() || leaf == "." || leaf == ".." || fs::is_directory(norm, ec))
        throw ConfigError(fmt::format("{} {}: names a directory; give a file name", option, text));
    check_name_length(norm, option);
    const auto rel = norm.lexically_relative(target_);
    if (!rel.empty() && *rel.begin() != ".." && rel != ".") return path(rel.string());
    if (fs::exists(norm, ec) && access(norm.c_str(), W_OK) != 0)
        throw ConfigError(fmt::format("{} {}: exists and is read-only", option, text));
    create_parents(norm.parent_path(), created_parents_, option, text);
    fs::path staged = norm.parent_path() / fmt::format(".{}.partial-{}", norm.filename().string(), ::getpid());
    const int id = remove_on_interrupt(staged);
    {
        std::ofstream probe(staged, std::ios::binary | std::ios::trunc);
        if (!probe) {
            forget_on_interrupt(id);
            throw ConfigError(
                fmt::format("{} {}: cannot write beside it in {}", option, text, norm.parent_path().string()));
        }
    }
    externals_.push_back({staged, norm, id});
    return staged;
}

void OutputDir::commit()
{
    InterruptGuard hold;  // a signal now waits until the output is whole
    std::error_code ec;
    if (!fs::exists(target_, ec)) {
        fs::rename(staging_, target_);
    } else if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
        fs::remove_all(staging_, ec);  // now holds the old output
    } else {
        // No atomic exchange on this file system: keep the old tree until the new one is in place.
        const fs::path old = target_.parent_path() / fmt::format(".{}.old-{}", target_.filename().string(), ::getpid());
        const int old_id = remove_on_interrupt(old);
        fs::remove_all(old, ec);
        fs::rename(target_, old);
        fs::rename(staging_, target_, ec);
        if (ec) {
            std::error_code back;
            fs::rename(old, target_, back);
            forget_on_interrupt(old_id);
            throw std::runtime_error(
                fmt::format("cannot move the new output into {}: {}", target_.string(), ec.message()));
        }
        fs::remove_all(old, ec);
        forget_on_interrupt(old_id);
    }
    forget_on_interrupt(cleanup_id_);
    for (auto& e : externals_) {
        fs::rename(e.staged, e.final_path);
        forget_on_interrupt(e.cleanup_id);
    }
    created_parents_.clear();
    committed_ = true;
}

}  // namespace sehdr::app

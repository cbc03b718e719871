// Runs the sehdr binary as a user would and captures exit code and stderr.
#pragma once

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace sehdr::testing {

struct CliResult {
    int exit_code;
    std::string output;  // stdout + stderr
};

inline CliResult run_cli(const std::string& args, const std::string& cwd = "")
{
    const std::string cmd =
        (cwd.empty() ? std::string() : "cd '" + cwd + "' && ") + std::string(SEHDR_BINARY) + " " + args + " 2>&1";
    CliResult r{-1, {}};
    FILE* p = popen(cmd.c_str(), "r");
    if (!p) return r;
    std::array<char, 4096> buf;
    std::size_t n;
    while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
    const int st = pclose(p);
    r.exit_code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return r;
}

inline void write_text(const std::filesystem::path& p, const std::string& s) { std::ofstream(p) << s; }

inline bool dir_has_files(const std::filesystem::path& p)
{
    if (!std::filesystem::exists(p)) return false;
    for (const auto& e : std::filesystem::recursive_directory_iterator(p))
        if (e.is_regular_file()) return true;
    return false;
}

}  // namespace sehdr::testing

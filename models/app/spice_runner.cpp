#include "app/spice_runner.hpp"

#include "app/subprocess.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstddef>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <optional>
#include <regex>
#include <stdexcept>
#include <vector>

#include <sys/resource.h>

namespace sehdr::app {

namespace {
double children_cpu_s()
{
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string read_text(const std::filesystem::path& p)
{
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// ngspice reports a failed step as "Timestep too small; time = 1.2e-05, timestep = ..."
// (or "time step too small"), and a failed start as "Transient op failed" or
// "gmin stepping failed".
std::string convergence_failure(const std::string& log)
{
    static const std::regex step(R"([Tt]ime ?step too small;? *(?:trouble)?[^\n]*?time *= *([-+0-9.eE]+))");
    std::smatch m;
    if (std::regex_search(log, m, step)) return fmt::format("timestep too small at t = {} s", m[1].str());
    if (log.find("imestep too small") != std::string::npos || log.find("ime step too small") != std::string::npos)
        return "timestep too small";
    for (const char* s : {"Transient op failed", "gmin stepping failed", "source stepping failed",
                          "simulation(s) aborted", "Error: no such", "singular matrix"})
        if (log.find(s) != std::string::npos) return s;
    return {};
}

// The last non-empty lines of ngspice's log, for messages (the log itself goes with the
// staging directory of a failed run).
std::string log_tail(const std::string& log, int lines)
{
    std::vector<std::string> v;
    std::string cur;
    for (char c : log) {
        if (c == '\n' || c == '\r') {
            if (cur.find_first_not_of(" \t") != std::string::npos) v.push_back(cur);
            cur.clear();
        } else
            cur += c;
    }
    if (cur.find_first_not_of(" \t") != std::string::npos) v.push_back(cur);
    std::string out;
    for (std::size_t i = v.size() > std::size_t(lines) ? v.size() - lines : 0; i < v.size(); ++i)
        out += (out.empty() ? "" : " | ") + v[i];
    return out;
}
}  // namespace

NgspiceRun run_ngspice(const std::filesystem::path& dir, const std::string& netlist, const std::string& raw_name,
                       double timeout_s, const std::string& what)
{
    SpawnOptions opt;
    opt.cwd = dir;
    opt.stdout_file = dir / "ngspice.log";
    opt.stderr_file = dir / "ngspice.log";
    opt.timeout = std::chrono::duration<double>(timeout_s);
    std::filesystem::remove(dir / raw_name);
    const double cpu0 = children_cpu_s();
    const SpawnResult r = run_process({"ngspice", "-b", netlist}, opt);
    const double cpu_s = children_cpu_s() - cpu0;
    if (!r.started)
        throw std::runtime_error(fmt::format(
            "cannot start ngspice ({}): install the Debian package ngspice (scripts/bootstrap.sh does)", r.error));
    const std::string log = read_text(dir / "ngspice.log");
    if (r.timed_out)
        throw std::runtime_error(fmt::format("ngspice on {} timed out after {:.0f} s (--timeout)", what, timeout_s));
    const std::string conv = convergence_failure(log);
    if (!conv.empty())
        throw std::runtime_error(
            fmt::format("ngspice failed to converge on {}: {}; ngspice: {}", what, conv, log_tail(log, 3)));
    if (!r.ok())
        throw std::runtime_error(
            fmt::format("ngspice on {} failed: {}; ngspice: {}", what, r.describe(), log_tail(log, 3)));
    NgspiceRun out;
    out.wall_s = r.wall_s;
    out.cpu_s = cpu_s;
    out.raw = read_raw_file(dir / raw_name);
    return out;
}

}  // namespace sehdr::app

#include "app/sweep_point.hpp"

#include "app/fork_server.hpp"
#include "app/interrupts.hpp"
#include "app/subprocess.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <exception>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>
#include <unistd.h>
#include <vector>

namespace fs = std::filesystem;

namespace sehdr::app {

void write_file_atomic(const fs::path& path, const std::string& text)
{
    const fs::path tmp = path.parent_path() / fmt::format(".{}.tmp-{}", path.filename().string(), ::getpid());
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        out << text;
        out.close();
        if (!out) throw std::runtime_error(fmt::format("cannot write {}", tmp.string()));
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw std::runtime_error(fmt::format("cannot write {}", path.string()));
    }
}

void write_point_dir(const fs::path& point_dir, const SweepSpec& spec, const SweepPoint& pt, const fs::path& cwd)
{
    fs::create_directories(point_dir);
    nlohmann::json j;
    j["id"] = pt.id;
    j["index"] = pt.index;
    j["swept"] = pt.swept;
    j["set"] = spec.set;
    j["base"] = spec.base.empty() ? nlohmann::json(nullptr) : nlohmann::json("base.yaml");
    j["base_origin"] = spec.base.empty() ? nlohmann::json(nullptr) : nlohmann::json(spec.base.string());
    j["cwd"] = cwd.string();  // relative scene paths in the base are relative to it, as for `sehdr run`
    j["timeout_s"] = spec.timeout_s;
    if (!spec.base.empty()) write_file_atomic(point_dir / "base.yaml", spec.base_text);
    write_file_atomic(point_dir / "point.json", j.dump(2) + "\n");
}

namespace {

std::string read_text(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// The child's own message: its last non-empty stderr line, without the program prefix.
std::string last_message(const fs::path& stderr_file)
{
    std::istringstream in(read_text(stderr_file));
    std::string line, last;
    while (std::getline(in, line))
        if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    for (const char* prefix : {"sehdr: error: ", "sehdr: "})
        if (last.rfind(prefix, 0) == 0) {
            last = last.substr(std::string(prefix).size());
            break;
        }
    while (!last.empty() && (last.back() == '\r' || last.back() == ' ')) last.pop_back();
    return last;
}

bool ended_by_stop_signal(const SpawnResult& r)
{
    for (int sig : {SIGINT, SIGTERM, SIGHUP})
        if (r.signal == sig || (r.signal == 0 && r.exit_code == 128 + sig)) return true;
    return false;
}

}  // namespace

bool run_point(const fs::path& point_dir_in, const std::atomic<bool>* cancel, int threads, ForkLauncher* launcher)
{
    const fs::path point_dir = fs::absolute(point_dir_in);
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(read_text(point_dir / "point.json"));
    } catch (const std::exception& e) {
        throw std::runtime_error(fmt::format("{}: not a sweep point ({})", point_dir.string(), e.what()));
    }
    // /proc/self/exe is this very program even when its file has been replaced
    // (a rebuild during a sweep): every point of a sweep runs the same binary.
    const std::string self = fs::exists("/proc/self/exe") ? "/proc/self/exe" : self_executable().string();
    std::vector<std::string> argv = {self, "run"};
    if (!j["base"].is_null()) {
        argv.emplace_back("--config");
        argv.push_back((point_dir / j["base"].get<std::string>()).string());
    }
    if (threads > 0) argv.insert(argv.end(), {"--set", fmt::format("run.threads={}", threads)});
    for (const auto& part : {"set", "swept"})
        for (const auto& kv : j[part]) {
            argv.emplace_back("--set");
            argv.push_back(kv[0].get<std::string>() + "=" + kv[1].get<std::string>());
        }
    const fs::path out = point_dir / "out";
    argv.insert(argv.end(), {"--out", out.string(), "--quiet"});
    // The sweep's start-up cache: points share their scene and probe choice (same outputs).
    const fs::path cache = point_dir.parent_path().parent_path() / "cache";
    if (std::error_code ec; fs::is_directory(cache, ec)) argv.insert(argv.end(), {"--start-cache", cache.string()});

    std::error_code ec;
    fs::remove_all(out, ec);  // a previous, interrupted attempt
    fs::remove(point_dir / "status.json", ec);
    // A point has its outputs only with its status: a second signal, which ends
    // the sweep at once, removes them; the status is written under the lock.
    OnInterruptRemove unfinished(out);

    SpawnOptions opt;
    opt.stdout_file = point_dir / "stdout.txt";
    opt.stderr_file = point_dir / "stderr.txt";
    const std::string cwd = j.value("cwd", std::string());
    if (!cwd.empty() && fs::is_directory(cwd)) opt.cwd = cwd;
    const double timeout = j.value("timeout_s", 0.0);
    if (timeout > 0) opt.timeout = std::chrono::duration<double>(timeout);
    opt.cancel = cancel;
    const SpawnResult r = launcher ? launcher->run(argv, opt) : run_process(argv, opt);

    // Ctrl-C on a terminal reaches the child too: a child ended by SIGINT,
    // SIGTERM or SIGHUP (killed, or cleaned up and exited with 128 + the signal)
    // while the sweep itself is being stopped is unfinished, not failed.
    const bool ended_by_signal = ended_by_stop_signal(r);
    if (cancel && !r.cancelled && ended_by_signal)
        for (int i = 0; i < 40 && !cancel->load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    if (r.cancelled || (cancel && cancel->load() && (r.signal != 0 || ended_by_signal))) {
        fs::remove_all(out, ec);
        return false;
    }

    nlohmann::json st;
    st["wall_s"] = r.wall_s;
    st["process"] = r.describe();
    std::string error;
    if (!r.started)
        error = r.describe();
    else if (r.timed_out)
        error = r.describe();
    else if (r.signal != 0)
        error = "crashed: " + r.describe();
    else if (r.exit_code != 0) {
        error = last_message(point_dir / "stderr.txt");
        if (error.empty()) error = r.describe();
    } else if (!fs::exists(out / "frames.csv"))
        error = "the run wrote no frames.csv";
    st["status"] = error.empty() ? "ok" : "failed";
    st["error"] = error;
    {
        InterruptGuard hold;
        write_file_atomic(point_dir / "status.json", st.dump(2) + "\n");
        unfinished.forget();
    }
    return true;
}

std::optional<PointStatus> read_point_status(const fs::path& point_dir)
{
    const fs::path p = point_dir / "status.json";
    if (!fs::exists(p)) return std::nullopt;
    try {
        const auto j = nlohmann::json::parse(read_text(p));
        PointStatus s;
        s.ok = j.at("status").get<std::string>() == "ok";
        s.error = j.value("error", std::string());
        s.wall_s = j.value("wall_s", 0.0);
        return s;
    } catch (const std::exception&) {
        return std::nullopt;  // damaged: treated as unfinished, rerun
    }
}

}  // namespace sehdr::app

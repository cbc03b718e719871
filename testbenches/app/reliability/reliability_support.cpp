#include "reliability_support.hpp"

#include "app/subprocess.hpp"
#include "sc_test_support.hpp"

#include <fcntl.h>
#include <fstream>
#include <spawn.h>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace fs = std::filesystem;

namespace sehdr::testing {

Run run_sehdr(const std::vector<std::string>& args, const std::vector<std::string>& extra_env)
{
    std::vector<std::string> argv{SEHDR_BINARY};
    argv.insert(argv.end(), args.begin(), args.end());
    const fs::path log = fs::temp_directory_path() / ("sehdr-rel-log-" + std::to_string(getpid()));
    remove_on_success(log);
    app::SpawnOptions opt;
    opt.stdout_file = opt.stderr_file = log;
    opt.extra_env = extra_env;
    opt.timeout = std::chrono::seconds(300);
    const auto r = app::run_process(argv, opt);
    Run out;
    out.exit_code = r.signal ? -1 : r.exit_code;
    out.signal = r.signal;
    out.output = read_file(log);
    fs::remove(log);
    return out;
}

pid_t start_sehdr(const std::vector<std::string>& args, const fs::path& log)
{
    std::vector<std::string> store{SEHDR_BINARY};
    store.insert(store.end(), args.begin(), args.end());
    std::vector<char*> argv;
    argv.reserve(store.size() + 1);
    for (auto& s : store) argv.push_back(s.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    pid_t pid = -1;
    if (posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid = -1;
    posix_spawn_file_actions_destroy(&fa);
    return pid;
}

int wait_sehdr(pid_t pid)
{
    int st = 0;
    while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
    if (WIFEXITED(st)) return WEXITSTATUS(st);
    if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
    return -1;
}

fs::path fresh_dir(const std::string& name)
{
    fs::path p = fs::temp_directory_path() / ("sehdr-rel-" + name + "-" + std::to_string(getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return remove_on_success(p);
}

std::map<std::string, std::string> snapshot(const fs::path& dir)
{
    std::map<std::string, std::string> m;
    if (!fs::exists(dir)) return m;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) m[fs::relative(e.path(), dir).string()] = read_file(e.path());
    return m;
}

std::vector<std::string> staging_leftovers(const fs::path& dir)
{
    std::vector<std::string> v;
    if (!fs::exists(dir)) return v;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string n = e.path().filename().string();
        if (n.find(".partial-") != std::string::npos || n.find(".old-") != std::string::npos) v.push_back(n);
    }
    return v;
}

std::string read_file(const fs::path& p)
{
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void write_file(const fs::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

std::vector<std::string> small_run(const fs::path& cfg_dir, const fs::path& out, bool plots)
{
    const fs::path cfg = cfg_dir / "small.yaml";
    write_file(cfg, std::string("array: {width: 16, height: 12}\nrun: {frames: 2}\noutput: {plots: ") +
                        (plots ? "true" : "false") + "}\n");
    return {"run", "--quiet", "--config", cfg.string(), "--out", out.string()};
}

}  // namespace sehdr::testing

// Start-up savings of sweep points, which must never change a result: the
// fork server (a point forked from a pre-started sehdr) against fresh
// processes, and the start-up cache (builtin scene, default probes) against
// runs without one.
#include "sweep_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstring>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// summary.json without its wall-clock timings: everything a run computed.
nlohmann::json summary_results(const fs::path& out)
{
    auto j = nlohmann::json::parse(read_text(out / "summary.json"));
    j.erase("timing");
    return j;
}

const char* kLean = "--set output.plots=false --set output.vcd= --set output.png_every=0";

std::vector<fs::path> entries(const fs::path& cache)
{
    std::vector<fs::path> v;
    for (const auto& e : fs::directory_iterator(cache))
        if (e.path().extension() == ".bin") v.push_back(e.path());
    std::sort(v.begin(), v.end());
    return v;
}

// An entry: its header (format line, build id, key), a NUL, then the payload.
struct Entry {
    std::string head, payload;
};
Entry split(const fs::path& p)
{
    const std::string all = read_text(p);
    const auto nul = all.find('\0');
    REQUIRE(nul != std::string::npos);
    return {all.substr(0, nul + 1), all.substr(nul + 1)};
}
void write_entry(const fs::path& p, const Entry& e)
{
    std::ofstream(p, std::ios::binary | std::ios::trunc) << e.head << e.payload;
}

}  // namespace

TEST_CASE("fork server: a sweep forked from a pre-started sehdr equals one of fresh processes (sweep.csv, frames.csv)")
{
    const auto d = scratch("forkserver");
    write_text(d / "spec.yaml", "set: {run.frames: 3, array.width: 64, array.height: 48}\n"
                                "grid: {pixel.v_mid: [0.9, 1.1, 5.0], noise.enabled: [false, true]}\n");
    const auto forked = run_cli("sweep --quiet --no-plots --jobs 2 --spec spec.yaml --out forked", d.string());
    const auto fresh =
        run_cli("sweep --quiet --no-plots --jobs 2 --fresh-processes --spec spec.yaml --out fresh", d.string());
    INFO(forked.output << fresh.output);
    // the Vmid = 5 V points fail alike (their own message), the others are identical
    CHECK(forked.exit_code == 3);
    CHECK(fresh.exit_code == 3);
    const auto a = read_csv_no_wall(d / "forked/sweep.csv"), b = read_csv_no_wall(d / "fresh/sweep.csv");
    REQUIRE(a.size() == 6);
    CHECK(a == b);
    CHECK_THAT(a[4].at("error"), Catch::Contains("pixel.v_mid"));
    for (const char* id : {"0000", "0001", "0002", "0003"}) {
        const fs::path p = fs::path("points") / id / "out";
        CHECK(read_text(d / "forked" / p / "frames.csv") == read_text(d / "fresh" / p / "frames.csv"));
        CHECK(summary_results(d / "forked" / p) == summary_results(d / "fresh" / p));
    }
}

TEST_CASE(
    "start-up cache: cold and warm runs equal a run without, the entries are really read, a foreign entry is ignored")
{
    const auto d = scratch("startcache");
    fs::create_directories(d / "cache");
    const std::string run = std::string("run --quiet --frames 3 --set array.width=96 --set array.height=72 ") + kLean;
    REQUIRE(run_cli(run + " --out plain", d.string()).exit_code == 0);
    REQUIRE(run_cli(run + " --out cold --start-cache cache", d.string()).exit_code == 0);
    const auto files = entries(d / "cache");
    REQUIRE(files.size() == 2);  // the builtin room and the default probe choice
    REQUIRE(run_cli(run + " --out warm --start-cache cache", d.string()).exit_code == 0);
    CHECK(entries(d / "cache") == files);
    for (const char* out : {"cold", "warm"}) {
        CHECK(read_text(d / out / "frames.csv") == read_text(d / "plain/frames.csv"));
        CHECK(summary_results(d / out) == summary_results(d / "plain"));
    }

    // Proof that a warm run reads the entries: altered payloads change its results.
    Entry scene{}, probes{};
    fs::path scene_file, probes_file;
    for (const auto& f : files) {
        const Entry e = split(f);
        if (e.head.find("builtin:room") != std::string::npos) scene = e, scene_file = f;
        if (e.head.find("default probes") != std::string::npos) probes = e, probes_file = f;
    }
    REQUIRE(scene.payload.size() == 96 * 72 * sizeof(double));
    REQUIRE_FALSE(probes.payload.empty());
    write_entry(probes_file, {probes.head, "0 1 2\n"});
    REQUIRE(run_cli(run + " --out probes_altered --start-cache cache", d.string()).exit_code == 0);
    const auto pa = summary_results(d / "probes_altered");
    CHECK(pa["probes"][0]["x"] == 0);
    CHECK(pa["probes"][1]["x"] == 1);
    CHECK(pa["probes"][2]["x"] == 2);
    write_entry(probes_file, probes);
    Entry flat = scene;  // a uniform room: no span at all
    for (std::size_t i = 0; i < flat.payload.size(); i += sizeof(double)) {
        const double one = 1.0;
        std::memcpy(flat.payload.data() + i, &one, sizeof one);
    }
    write_entry(scene_file, flat);
    REQUIRE(run_cli(run + " --out scene_altered --start-cache cache", d.string()).exit_code == 0);
    CHECK(summary_results(d / "scene_altered")["scene"]["span_db_frame0"].get<double>() == 0.0);
    const auto plain = summary_results(d / "plain");
    CHECK(plain["scene"]["span_db_frame0"].get<double>() > 60.0);

    // An entry whose stored header differs (another build, another key) is a miss: recomputed, rewritten.
    Entry foreign = scene;
    foreign.head[foreign.head.find('\n') + 1] ^= 1;  // first character of the build id
    write_entry(scene_file, foreign);
    write_entry(probes_file, {std::string("not a cache entry"), "x"});
    REQUIRE(run_cli(run + " --out rewritten --start-cache cache", d.string()).exit_code == 0);
    CHECK(summary_results(d / "rewritten") == plain);
    CHECK(read_text(d / "rewritten/frames.csv") == read_text(d / "plain/frames.csv"));
    CHECK(split(scene_file).head == scene.head);
    CHECK(split(scene_file).payload == scene.payload);
}

TEST_CASE("start-up: a lean default run and a forked sweep never load OpenCV's imgproc, photo or image codecs")
{
    // The loader reports every library it opens (LD_DEBUG=files, on stderr):
    // libsystemc is there (the check sees libraries), the lazily loaded
    // ones are not, because nothing of a sweep point calls them.
    const auto d = scratch("lazyopencv");
    const auto run =
        run_cli_env("LD_DEBUG=files ", std::string("run --quiet --frames 2 --out plain ") + kLean, d.string());
    REQUIRE(run.exit_code == 0);
    CHECK_THAT(run.output, Catch::Contains("libsystemc"));
    for (const char* lib : {"libopencv_imgproc", "libopencv_photo", "libopencv_imgcodecs"}) {
        INFO(lib);
        CHECK_THAT(run.output, !Catch::Contains(lib));
    }
    write_text(d / "spec.yaml", "set: {run.frames: 2, array.width: 64, array.height: 48}\n"
                                "grid: {noise.seed: [1, 2, 3]}\n");
    for (const char* mode : {"", " --fresh-processes"}) {
        const std::string out = *mode ? "fresh" : "forked";
        const auto sweep = run_cli_env(
            "LD_DEBUG=files ",
            "sweep --quiet --no-plots --jobs 2" + std::string(mode) + " --spec spec.yaml --out " + out, d.string());
        INFO(out);
        REQUIRE(sweep.exit_code == 0);
        // The sweep and its fork servers report here, each point in its stderr.txt
        // (a fresh point loads everything itself; a forked one nothing).
        std::string all = sweep.output;
        for (const char* id : {"0000", "0001", "0002"}) {
            const std::string point = read_text(d / out / "points" / id / "stderr.txt");
            if (*mode) CHECK_THAT(point, Catch::Contains("libsystemc"));
            all += point;
        }
        CHECK_THAT(all, Catch::Contains("libsystemc"));
        for (const char* lib : {"libopencv_imgproc", "libopencv_photo", "libopencv_imgcodecs"}) {
            INFO(lib);
            CHECK_THAT(all, !Catch::Contains(lib));
        }
    }
}

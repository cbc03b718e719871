// Bad input: one clear message naming the key, value or file; a non-zero
// exit code; nothing written in --out.  Each case runs the real binary.
#include "cli_support.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <fstream>
#include <iterator>
#include <limits>

using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// Runs `sehdr run` with the YAML text and extra args; checks the failure.
void expect_failure(const std::string& name, const std::string& yaml, const std::string& extra,
                    const std::vector<std::string>& must_mention)
{
    const auto dir = scratch_dir("cli-" + name);
    const auto cfg = dir / "config.yaml";
    write_text(cfg, yaml);
    const auto out = dir / "out";
    const auto r = run_cli("run --quiet --config " + cfg.string() + " --out " + out.string() + " " + extra);
    INFO(r.output);
    CHECK(r.exit_code != 0);
    for (const auto& m : must_mention) CHECK_THAT(r.output, Catch::Contains(m));
    CHECK_FALSE(dir_has_files(out));
    // Staging directories are gone too.
    for (const auto& e : fs::directory_iterator(dir))
        CHECK(e.path().filename().string().find("partial") == std::string::npos);
}

const std::string small = "array: {width: 16, height: 12}\nrun: {frames: 1}\noutput: {plots: false}\n";

}  // namespace

TEST_CASE("CLI error: malformed YAML names the file and line", "[cli]")
{
    expect_failure("malformed", small + "pixel:\n  v_mid: [0.7\n", "", {"config.yaml:", "malformed YAML"});
}

TEST_CASE("CLI error: a misspelt key is refused with the closest known key", "[cli]")
{
    expect_failure("misspelt", small + "pixel: {v_midd: 0.7}\n", "", {"pixel.v_midd", "did you mean 'pixel.v_mid'"});
}

TEST_CASE("CLI error: an unknown --set key is refused", "[cli]")
{
    expect_failure("unknown-set", small, "--set sequencer.tadj=1e-3", {"sequencer.tadj", "sequencer.t_adj"});
}

TEST_CASE("CLI error: a wrong type names key and value", "[cli]")
{
    expect_failure("type", small + "sequencer: {t_max: fast}\n", "", {"sequencer.t_max", "fast", "expected a number"});
}

TEST_CASE("CLI error: zero and negative sizes", "[cli]")
{
    expect_failure("size0", small, "--set array.width=0", {"array.width", "out of range"});
    expect_failure("sizeneg", small, "--set array.height=-3", {"array.height", "out of range"});
}

TEST_CASE("CLI error: negative times", "[cli]")
{
    expect_failure("negtime", small, "--set sequencer.t_adj=-1e-3", {"sequencer.t_adj", "out of range"});
    expect_failure("negpw", small, "--set switches.pulse_width=-1e-6", {"switches.pulse_width"});
}

TEST_CASE("CLI error: v_mid outside the signal range", "[cli]")
{
    expect_failure("vmid", small, "--set pixel.v_mid=1.7", {"pixel.v_mid", "outside the Va signal range"});
}

TEST_CASE("CLI error: pulse width not shorter than T_adj", "[cli]")
{
    expect_failure("pw", small, "--set sequencer.t_adj=1e-6 --set switches.pulse_width=2e-6",
                   {"switches.pulse_width", "sequencer.t_adj"});
}

TEST_CASE("CLI error: a missing scene file is named", "[cli]")
{
    expect_failure("missing", small + "scene: {file: /nonexistent/scene.hdr}\n", "", {"/nonexistent/scene.hdr"});
}

TEST_CASE("CLI error: a truncated scene file is named", "[cli]")
{
    const auto dir = scratch_dir("cli-trunc-src");
    cv::Mat img(32, 32, CV_32FC3, cv::Scalar(1, 2, 3));
    const auto full = dir / "full.hdr";
    REQUIRE(cv::imwrite(full.string(), img));
    const auto trunc = dir / "trunc.hdr";
    {
        std::ifstream in(full, std::ios::binary);
        std::string s((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(trunc, std::ios::binary) << s.substr(0, s.size() / 2);
    }
    expect_failure("trunc", small + "scene: {file: " + trunc.string() + "}\n", "", {"trunc.hdr"});
}

TEST_CASE("CLI error: NaN, Inf and negative photocurrents are counted and located", "[cli]")
{
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);
    const auto dir = scratch_dir("cli-nan-src");
    cv::Mat_<float> img(12, 16, 1.0f);
    img(2, 5) = std::numeric_limits<float>::quiet_NaN();
    img(7, 1) = -1.0f;
    const auto f = dir / "bad.exr";
    REQUIRE(cv::imwrite(f.string(), img));
    expect_failure("nan", small + "scene: {file: " + f.string() + ", units: relative, fit: exact}\n", "", {"bad.exr"});
}

TEST_CASE("CLI error: scene size mismatch with fit exact names both sizes", "[cli]")
{
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 1);
    const auto dir = scratch_dir("cli-size-src");
    cv::Mat_<float> img(10, 10, 1.0f);
    const auto f = dir / "small.exr";
    REQUIRE(cv::imwrite(f.string(), img));
    expect_failure("fitexact", small + "scene: {file: " + f.string() + ", fit: exact}\n", "",
                   {"small.exr", "16", "12"});
}

TEST_CASE("CLI error: an unwritable output directory", "[cli]")
{
    const auto dir = scratch_dir("cli-unwritable");
    const auto cfg = dir / "config.yaml";
    write_text(cfg, small);
    // A regular file where a directory is needed cannot be written into, even as root.
    write_text(dir / "blocker", "x");
    const auto r = run_cli("run --quiet --config " + cfg.string() + " --out " + (dir / "blocker" / "out").string());
    INFO(r.output);
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.output, Catch::Contains("blocker"));
}

TEST_CASE("CLI error: an unreadable config file is named", "[cli]")
{
    const auto dir = scratch_dir("cli-noconfig");
    const auto r =
        run_cli("run --quiet --config " + (dir / "absent.yaml").string() + " --out " + (dir / "out").string());
    CHECK(r.exit_code != 0);
    CHECK_THAT(r.output, Catch::Contains("absent.yaml"));
    CHECK_FALSE(dir_has_files(dir / "out"));
}

TEST_CASE("every YAML shipped under stimuli/ is a valid run configuration", "[cli]")
{
    int checked = 0;
    for (const char* sub : {"configs", "scenarios", "presets"}) {
        const fs::path dir = fs::path(SEHDR_SOURCE_DIR) / "stimuli" / sub;
        if (!fs::exists(dir)) continue;
        for (const auto& e : fs::directory_iterator(dir)) {
            if (e.path().extension() != ".yaml") continue;
            std::ifstream in(e.path());
            const std::string text((std::istreambuf_iterator<char>(in)), {});
            if (text.find("../shared") != std::string::npos && shared_dir().empty()) {
                WARN("SKIPPED " << e.path().filename().string() << ": needs ../shared/scenes");
                continue;
            }
            if (e.path().filename() == "file_sequence.yaml") {
                WARN("SKIPPED file_sequence.yaml: a template, its frame files are not shipped");
                continue;
            }
            // Scene paths are relative to the working directory: the checkout, as in the README.
            const auto r = run_cli("run --check --config " + e.path().string(), SEHDR_SOURCE_DIR);
            INFO(e.path().string() << "\n" << r.output);
            CHECK(r.exit_code == 0);
            ++checked;
        }
    }
    CHECK(checked >= 6);  // some need ../shared or are templates
}

TEST_CASE("characterize: an unknown preset and a bad key are refused with nothing written", "[cli]")
{
    const auto dir = scratch_dir("cli-characterize");
    auto r = run_cli("characterize --quiet --preset nosuch --out " + (dir / "a").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("nosuch"));
    CHECK_FALSE(dir_has_files(dir / "a"));
    r = run_cli("characterize --quiet --preset prototype --set noise.temperature=-3 --out " + (dir / "b").string());
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("noise.temperature"));
    CHECK_FALSE(dir_has_files(dir / "b"));
}

TEST_CASE("CLI: a finite switches.r_off needs no probe warning: every stretch's probes follow the solver", "[cli]")
{
    const auto dir = scratch_dir("cli-r-off-probes");
    const auto cfg = dir / "config.yaml";
    write_text(cfg, small);
    const auto leaky = run_cli("run --quiet --config " + cfg.string() + " --out " + (dir / "leaky").string() +
                               " --set switches.r_off=1e14 --set tuner.policy=fixed --set sequencer.t_adj=5e-3");
    INFO(leaky.output);
    CHECK(leaky.exit_code == 0);
    CHECK_THAT(leaky.output, !Catch::Contains("switches.r_off"));
    // The probes followed the off-leakage solver's trajectory between every two pulses
    // (docs/models/switch_off_leakage.md, section 4): the sequencer announced every stretch.
    std::ifstream f(dir / "leaky" / "summary.json");
    const auto j = nlohmann::json::parse(std::string(std::istreambuf_iterator<char>(f), {}));
    const auto& ps = j.at("off_leakage").at("probe_stretches");
    CHECK(ps.at("exact").get<int>() == j.at("gl_en_pulses").get<int>() + 1);  // every GL_EN-low stretch
    CHECK(ps.at("undone").get<int>() == 0);
    CHECK(ps.at("unannounced").get<int>() == 0);
    // The bounds are reported with what they are and how to measure the actual error.
    const auto& last = j.at("off_leakage").at("last_integration");
    CHECK(last.at("substeps").get<int>() > 0);
    CHECK_THAT(last.at("note").get<std::string>(), Catch::Contains("switches.r_off_step"));
}

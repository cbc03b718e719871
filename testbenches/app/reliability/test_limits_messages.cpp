// The remaining bad-input classes: a VCD whose display samples would explode,
// the mismatched RC solver on a single row or column, ranges printed for
// people, and channel counts as the file declares them.
#include "app/full_config.hpp"
#include "config/param_registry.hpp"
#include "stimuli/image_header.hpp"
#include "stimuli/scene_file.hpp"

#include "reliability_support.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <regex>
#include <tuple>

using namespace sehdr;
using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

const std::string small = "array: {width: 16, height: 12}\nrun: {frames: 1}\noutput: {plots: false}\n";

Run check_config(const fs::path& dir, const std::string& yaml, const std::vector<std::string>& sets)
{
    write_file(dir / "c.yaml", yaml);
    std::vector<std::string> args{"run", "--check", "--config", (dir / "c.yaml").string()};
    for (const auto& s : sets) args.insert(args.end(), {"--set", s});
    return run_sehdr(args);
}

// A run of 20 or more digits: a range bound printed as a 309-digit DBL_MAX or similar.
bool has_huge_number(const std::string& s) { return std::regex_search(s, std::regex("[0-9]{20,}")); }

}  // namespace

TEST_CASE("VCD display samples: the derived per-frame limit is exact and names the keys", "[reliability][limits]")
{
    const auto dir = fresh_dir("vcdcap");
    // N x frame_period / t_max = 1000 x 0.11 s / 1.1 ms = 100 000 = the limit: accepted;
    // t_max = 1 ms gives 110 000: refused, before anything is written.
    const std::string yaml = small + "sequencer: {t_adj: 0, frame_period: 0.11}\n";
    const std::vector<std::string> base{"output.vcd=v.vcd", "output.vcd_samples_per_frame=1000"};
    REQUIRE(app::max_vcd_samples_per_frame == 100000);
    auto at = base;
    at.emplace_back("sequencer.t_max=1.1e-3");
    const auto ok = check_config(dir, yaml, at);
    INFO(ok.output);
    CHECK(ok.exit_code == 0);

    auto above = base;
    above.emplace_back("sequencer.t_max=1e-3");
    const auto r = check_config(dir, yaml, above);
    INFO(r.output);
    CHECK(r.exit_code == 2);
    for (const char* m :
         {"output.vcd_samples_per_frame", "sequencer.t_max", "sequencer.frame_period", "1.1e+05", "100000"})
        CHECK_THAT(r.output, Catch::Contains(m));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);

    // t_max at its minimum: refused with a VCD, accepted with breakpoints only or without a VCD.
    const auto tiny = check_config(dir, yaml, {"output.vcd=v.vcd", "sequencer.t_max=1e-6"});
    INFO(tiny.output);
    CHECK(tiny.exit_code == 2);
    CHECK_THAT(tiny.output, Catch::Contains("4.4e+07 display samples per frame"));
    CHECK(check_config(dir, yaml, {"output.vcd=v.vcd", "sequencer.t_max=1e-6", "output.vcd_samples_per_frame=0"})
              .exit_code == 0);
    CHECK(check_config(dir, yaml, {"output.vcd=", "sequencer.t_max=1e-6"}).exit_code == 0);
}

TEST_CASE(
    "RC switches with mismatch on a single row or column: refused up front naming the keys; without mismatch it runs",
    "[reliability][limits]")
{
    const auto dir = fresh_dir("rc1d");
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 8}, {8, 1}, {1, 1}}) {
        const auto r = check_config(dir, small,
                                    {"array.width=" + std::to_string(w), "array.height=" + std::to_string(h),
                                     "switches.model=rc", "mismatch.enabled=true"});
        INFO(w << "x" << h << ": " << r.output);
        CHECK(r.exit_code == 2);
        for (const char* m : {"switches.model = rc", "mismatch.enabled = true", "array.width", "array.height"})
            CHECK_THAT(r.output, Catch::Contains(m));
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    }
    // The uniform RC solver and the ideal switches with mismatch do handle one column: a real run.
    for (const std::vector<std::string>& sets :
         {std::vector<std::string>{"switches.model=rc", "mismatch.enabled=false"},
          std::vector<std::string>{"switches.model=ideal", "mismatch.enabled=true"}}) {
        write_file(dir / "c.yaml", small);
        std::vector<std::string> args{"run",      "--quiet",
                                      "--config", (dir / "c.yaml").string(),
                                      "--out",    (dir / "out").string(),
                                      "--set",    "array.width=1",
                                      "--set",    "array.height=8",
                                      "--set",    "tuner.policy=fixed",
                                      "--set",    "sequencer.t_adj=1e-3"};
        for (const auto& s : sets) args.insert(args.end(), {"--set", s});
        const auto r = run_sehdr(args);
        INFO(r.output);
        CHECK(r.exit_code == 0);
        CHECK(fs::exists(dir / "out" / "frames.csv"));
        fs::remove_all(dir / "out");
    }
}

TEST_CASE("ranges are printed for people: no key's range and no option check prints a huge number",
          "[reliability][input]")
{
    // Every registered key's range as messages and `sehdr params` print it.
    config::Registry reg;
    app::FullConfig cfg;
    app::register_all(reg, cfg);
    int ranged = 0;
    for (const auto& p : reg.params()) {
        const std::string t = p->range_text();
        if (t.empty() || (t[0] != '[' && t[0] != '(')) continue;  // no range, or a list of choices
        INFO(p->key() << ": " << t);
        CHECK(t.size() <= 40);
        CHECK_FALSE(has_huge_number(t));
        ++ranged;
    }
    CHECK(ranged > 80);
    // A bound that was 13 digits is now short and still exact.
    const auto* r_on = reg.find("switches.r_on");
    REQUIRE(r_on);
    CHECK(r_on->range_text() == "(0, 1e12]");

    const auto dir = fresh_dir("ranges");
    write_file(dir / "c.yaml", small);
    for (const auto& [args, mention] : std::vector<std::pair<std::vector<std::string>, std::string>>{
             {{"run", "--check", "--config", (dir / "c.yaml").string(), "--set", "switches.r_on=1e13"}, "(0, 1e12]"},
             {{"run", "--check", "--frames", "0"}, "--frames"},
             {{"run", "--check", "--frames", "-5"}, "a whole number >= 1"},
             {{"sweep", "--jobs", "-3", "--dry-run"}, "--jobs"},
             {{"sweep", "--jobs", "x", "--dry-run"}, "'x'"},
             {{"compare", "--loop-frames", "0", "--out", (dir / "o").string()}, "--loop-frames"},
         }) {
        const auto r = run_sehdr(args);
        INFO(r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains(mention));
        CHECK_FALSE(has_huge_number(r.output));
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
    }
}

TEST_CASE("scene files: channel counts are the file's own, not the decoder's expansion", "[reliability][input]")
{
    const auto dir = fresh_dir("channels");
    // A 4x3 16-bit grey + alpha PNG (colour type 4): OpenCV decodes it as 4 channels.
    const unsigned char grey_alpha[] = {
        0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00,
        0x00, 0x04, 0x00, 0x00, 0x00, 0x03, 0x10, 0x04, 0x00, 0x00, 0x00, 0x4e, 0x6d, 0xba, 0x0e, 0x00, 0x00, 0x00,
        0x0f, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9c, 0x63, 0x10, 0x50, 0x40, 0x85, 0x0c, 0x04, 0x05, 0x00, 0x72, 0x33,
        0x04, 0x81, 0xa7, 0x0d, 0x40, 0x4b, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
    write_file(dir / "ga.png", std::string(reinterpret_cast<const char*>(grey_alpha), sizeof grey_alpha));
    REQUIRE(cv::imread((dir / "ga.png").string(), cv::IMREAD_UNCHANGED).channels() == 4);  // the expansion
    const auto dims = stimuli::read_image_dims((dir / "ga.png").string());
    REQUIRE(dims);
    CHECK(dims->channels == 2);
    CHECK(dims->channel_names == "grey + alpha");

    // 16-bit RGBA PNG: 4 channels in the file too.
    cv::Mat_<cv::Vec4w> rgba(3, 4, cv::Vec4w(1000, 2000, 3000, 65535));
    REQUIRE(cv::imwrite((dir / "rgba.png").string(), rgba));
    // Mono and colour files declare 1 and 3.
    cv::Mat_<cv::Vec3f> rgb(3, 4, cv::Vec3f(0.1f, 0.2f, 0.3f));
    REQUIRE(cv::imwrite((dir / "rgb.exr").string(), rgb));
    REQUIRE(cv::imwrite((dir / "rgb.tiff").string(), rgb));
    REQUIRE(cv::imwrite((dir / "rgb.hdr").string(), rgb));
    cv::Mat_<std::uint16_t> mono(3, 4, std::uint16_t(500));
    REQUIRE(cv::imwrite((dir / "mono.tiff").string(), mono));
    for (const auto& [file, n] : std::vector<std::pair<std::string, int>>{
             {"rgba.png", 4}, {"rgb.exr", 3}, {"rgb.tiff", 3}, {"rgb.hdr", 3}, {"mono.tiff", 1}}) {
        const auto d = stimuli::read_image_dims((dir / file).string());
        INFO(file);
        REQUIRE(d);
        CHECK(d->channels == n);
        CHECK(d->width == 4);
        CHECK(d->height == 3);
    }

    for (const auto& [file, mention] : std::vector<std::pair<std::string, std::string>>{
             {"ga.png", "PNG file with 2 channels (grey + alpha) unsupported"},
             {"rgba.png", "PNG file with 4 channels (RGB + alpha) unsupported"}}) {
        try {
            stimuli::load_scene_file((dir / file).string(), "scene.file");
            FAIL(file << " was accepted");
        } catch (const config::ConfigError& e) {
            const std::string m = e.what();
            INFO(m);
            CHECK_THAT(m, Catch::Contains(mention));
            CHECK_THAT(m, Catch::Contains("remove the alpha channel"));
            CHECK_THAT(m, Catch::Contains("scene.file"));
        }
    }
}

TEST_CASE("scene files in formats without a header check are held to the scene pixel limit by the decoder",
          "[reliability][limits]")
{
    // A 54-byte BMP declaring 20000 x 20000 pixels (400 M > 2^25): refused before decoding.
    const auto dir = fresh_dir("bmp");
    std::string bmp(54, '\0');
    const auto le32 = [&](std::size_t at, std::uint32_t v) {
        for (int k = 0; k < 4; ++k) bmp[at + k] = char((v >> (8 * k)) & 0xff);
    };
    bmp[0] = 'B', bmp[1] = 'M';
    le32(2, 54), le32(10, 54), le32(14, 40), le32(18, 20000), le32(22, 20000);
    bmp[26] = 1, bmp[28] = 24;
    write_file(dir / "huge.bmp", bmp);
    write_file(dir / "c.yaml", small + "scene: {file: " + (dir / "huge.bmp").string() + "}\n");
    const auto r = run_sehdr({"run", "--check", "--config", (dir / "c.yaml").string()});
    INFO(r.output);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.output, Catch::Contains("scene.file"));
    CHECK_THAT(r.output, Catch::Contains("33554432"));
    CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
}

// Every fixed_best grid point, exposure ratio and motion frame of `sehdr compare`
// is a simulation: the counts are bounded up front (a huge --grid ran for ever;
// --motion-frame near INT_MAX overflowed the burst's frame numbers).
TEST_CASE("compare: grid points, exposures and the motion frame are bounded up front", "[reliability][limits]")
{
    const auto dir = fresh_dir("compare-bounds");
    std::string many_ratios = "1";
    for (int i = 2; i <= 65; ++i) many_ratios += "," + std::to_string(i);
    for (const auto& [opt, value, mention] : std::vector<std::tuple<std::string, std::string, std::string>>{
             {"--grid", "25", "--grid 25: 2 to 24 points"},
             {"--grid", "2147483647", "--grid 2147483647: 2 to 24 points"},
             {"--motion-frame", "2147483647", "--motion-frame 2147483647: must be a frame from 0 to 1000000"},
             {"--motion-frame", "-1", "--motion-frame -1"},
             {"--exposure-ratios", many_ratios, "65 ratios; at most 64 exposures"},
         }) {
        const auto r = run_sehdr({"compare", "--quiet", opt, value, "--out", (dir / "o").string()});
        INFO(opt << " " << value << ":\n" << r.output);
        CHECK(r.exit_code == 2);
        CHECK_THAT(r.output, Catch::Contains(mention));
        CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
        CHECK_FALSE(fs::exists(dir / "o"));
        CHECK(staging_leftovers(dir).empty());
    }
}

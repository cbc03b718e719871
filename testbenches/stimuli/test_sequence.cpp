// Sequences: file lists, illumination keyframes, region lights, pan, spots,
// flicker through make_stimulus, determinism, and their errors.
#include <catch2/catch.hpp>

#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include "sc_test_support.hpp"
#include "stimuli/flicker.hpp"
#include "stimuli/sequence_eval.hpp"
#include "stimuli/stimulus.hpp"
#include "test_support.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

std::string fmt_pattern(const fs::path& dir, int n)
{
    return "{pattern: '" + (dir / "f_%04d.exr").string() + "', first: 0, count: " + std::to_string(n) + "}";
}

// Files f_0000.exr.. with constant value (k+1), 8x6.
fs::path write_frames(const std::string& name, int n)
{
    auto dir = sehdr::testing::scratch_dir(name);
    for (int k = 0; k < n; ++k) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "f_%04d.exr", k);
        REQUIRE(cv::imwrite((dir / buf).string(), cv::Mat(6, 8, CV_32F, cv::Scalar(k + 1.0))));
    }
    return dir;
}

SceneConfig photocurrent_files(const fs::path& dir, int n)
{
    SceneConfig c;
    c.units = sehdr::stimuli::SceneUnits::photocurrent;
    c.fit = sehdr::stimuli::SceneFit::exact;
    c.scale = 1e-12;
    c.sequence.files = parse_files(YAML::Load(fmt_pattern(dir, n)), "test.yaml:3");
    return c;
}

}  // namespace

TEST_CASE("a file sequence gives file k at frame k, then loops or holds", "[stimuli][sequence]")
{
    const auto dir = write_frames("stim-seq-files", 3);
    SceneConfig c = photocurrent_files(dir, 3);
    REQUIRE(c.sequence.files.paths.size() == 3);
    CHECK(c.sequence.files.paths[2] == (dir / "f_0002.exr").string());
    auto src = make_stimulus(c, 8, 6);
    CHECK(src->frame(0, 0.1).photocurrent_a(2, 3) == 1e-12);
    CHECK(src->frame(2, 0.1).photocurrent_a(2, 3) == 3e-12);
    CHECK(src->frame(4, 0.1).photocurrent_a(2, 3) == 2e-12);  // loop: 4 % 3 = 1
    c.sequence.after_end = sehdr::stimuli::AfterEnd::hold;
    src = make_stimulus(c, 8, 6);
    CHECK(src->frame(4, 0.1).photocurrent_a(2, 3) == 3e-12);
}

TEST_CASE("relative units scale a file sequence by frame 0 only", "[stimuli][sequence][radiometry]")
{
    const auto dir = write_frames("stim-seq-rel", 3);
    SceneConfig c = photocurrent_files(dir, 3);
    c.units = sehdr::stimuli::SceneUnits::relative;
    const auto src = make_stimulus(c, 8, 6);
    CHECK(cv::mean(src->frame(0, 0.1).photocurrent_a)[0] == Approx(1.5e-12).epsilon(1e-15));
    CHECK(cv::mean(src->frame(2, 0.1).photocurrent_a)[0] == Approx(4.5e-12).epsilon(1e-15));  // 3x brighter file
}

TEST_CASE("a missing frame is refused before anything runs, naming frame and file", "[stimuli][sequence][errors]")
{
    const auto dir = write_frames("stim-seq-missing", 3);
    fs::remove(dir / "f_0001.exr");
    const SceneConfig c = photocurrent_files(dir, 3);
    CHECK_THROWS_WITH(make_stimulus(c, 8, 6), Contains("sequence.files[1]") && Contains("test.yaml:3") &&
                                                  Contains("f_0001.exr") && Contains("does not exist"));
}

TEST_CASE("sequence frames of different sizes are refused", "[stimuli][sequence][errors]")
{
    const auto dir = write_frames("stim-seq-size", 2);
    REQUIRE(cv::imwrite((dir / "f_0001.exr").string(), cv::Mat(6, 9, CV_32F, cv::Scalar(1.0))));
    const SceneConfig c = photocurrent_files(dir, 2);
    CHECK_THROWS_WITH(make_stimulus(c, 8, 6),
                      Contains("sequence.files[1]") && Contains("9x6") && Contains("scene.fit = exact"));
}

TEST_CASE("bad file lists are refused naming the key", "[stimuli][sequence][errors]")
{
    CHECK_THROWS_WITH(parse_files(YAML::Load("{pattern: 'a_%s.exr', count: 2}"), "r.yaml:4"),
                      Contains("sequence.files.pattern") && Contains("r.yaml:4"));
    CHECK_THROWS_WITH(parse_files(YAML::Load("{pattern: 'a.exr', count: 2}"), "r.yaml:4"), Contains("exactly one %d"));
    CHECK_THROWS_WITH(parse_files(YAML::Load("{pattern: 'a%d.exr'}"), "r.yaml:4"),
                      Contains("sequence.files.count") && Contains("missing"));
    CHECK_THROWS_WITH(parse_files(YAML::Load("[a.exr, [b]]"), "r.yaml:4"), Contains("sequence.files[1]"));
    CHECK_THROWS_WITH(parse_files(YAML::Load("{pattern: 'a%d.exr', count: 2, step: 3}"), "r.yaml:4"),
                      Contains("sequence.files.step") && Contains("unknown key"));
}

TEST_CASE("illumination keyframes ramp linearly, logarithmically or in steps", "[stimuli][sequence]")
{
    Illumination il =
        parse_illumination(YAML::Load("{interpolation: linear, keys: [[2, 1.0], [6, 3.0], [7, 0.5]]}"), "t");
    CHECK(illumination_gain(il, 0) == 1.0);  // held before the first key
    CHECK(illumination_gain(il, 4) == 2.0);
    CHECK(illumination_gain(il, 7) == 0.5);
    CHECK(illumination_gain(il, 100) == 0.5);
    il = parse_illumination(YAML::Load("{interpolation: log, keys: [[0, 1], [4, 10000]]}"), "t");
    CHECK(illumination_gain(il, 1) == Approx(10.0).epsilon(1e-14));  // 20 dB per frame
    CHECK(illumination_gain(il, 3) == Approx(1000.0).epsilon(1e-14));
    il = parse_illumination(YAML::Load("{interpolation: step, keys: [[0, 1], [5, 100]]}"), "t");
    CHECK(illumination_gain(il, 4) == 1.0);
    CHECK(illumination_gain(il, 5) == 100.0);
    // Bare list shorthand: linear.
    il = parse_illumination(YAML::Load("[[0, 0], [10, 1]]"), "t");
    CHECK(illumination_gain(il, 3) == Approx(0.3).epsilon(1e-15));
}

TEST_CASE("illumination gain multiplies the whole frame", "[stimuli][sequence]")
{
    SceneConfig c;
    c.sequence.illumination = parse_illumination(YAML::Load("{interpolation: step, keys: [[0, 1], [3, 100]]}"), "t");
    const auto src = make_stimulus(c, 64, 48);
    const auto f0 = src->frame(0, 0.1).photocurrent_a, f3 = src->frame(3, 0.1).photocurrent_a;
    CHECK(f3(10, 10) == Approx(100.0 * f0(10, 10)).epsilon(1e-15));
    CHECK(cv::mean(f3)[0] == Approx(1.5e-10).epsilon(1e-12));
}

TEST_CASE("non-monotonic or bad illumination keys are refused naming the key", "[stimuli][sequence][errors]")
{
    CHECK_THROWS_WITH(parse_illumination(YAML::Load("{keys: [[0, 1], [5, 2], [5, 3]]}"), "run.yaml:9"),
                      Contains("sequence.illumination.keys[2]") && Contains("run.yaml:9") &&
                          Contains("strictly increasing"));
    CHECK_THROWS_WITH(parse_illumination(YAML::Load("[[3, 1], [1, 2]]"), "run.yaml:9"),
                      Contains("sequence.illumination[1]") && Contains("frame 1 does not follow frame 3"));
    CHECK_THROWS_WITH(parse_illumination(YAML::Load("{interpolation: log, keys: [[0, 0], [5, 2]]}"), "r"),
                      Contains("log interpolation needs gains > 0"));
    CHECK_THROWS_WITH(parse_illumination(YAML::Load("{interpolation: cubic, keys: []}"), "r"),
                      Contains("sequence.illumination.interpolation") && Contains("cubic"));
    CHECK_THROWS_WITH(parse_illumination(YAML::Load("[[0, -1]]"), "r"), Contains("gain -1 is negative"));
    CHECK_THROWS_WITH(parse_illumination(YAML::Load("[[0.5, 1]]"), "r"), Contains("not an integer"));
}

TEST_CASE("a region light switches on and off at its frames", "[stimuli][sequence]")
{
    SceneConfig c;
    c.sequence.lights = parse_lights(YAML::Load("[{rect: [4, 2, 10, 5], gain: 1000, on: 2, off: 5}]"), "t");
    const auto src = make_stimulus(c, 32, 24);
    const auto f1 = src->frame(1, 0.1).photocurrent_a, f2 = src->frame(2, 0.1).photocurrent_a;
    const auto f5 = src->frame(5, 0.1).photocurrent_a;
    CHECK(f2(2, 4) == Approx(1000.0 * f1(2, 4)).epsilon(1e-15));
    CHECK(f2(6, 13) == Approx(1000.0 * f1(6, 13)).epsilon(1e-15));
    CHECK(f2(7, 13) == f1(7, 13));  // just outside
    CHECK(f2(6, 14) == f1(6, 14));
    CHECK(stimuli_test::identical(f5, f1));
}

TEST_CASE("region lights outside the array or with bad keys are refused", "[stimuli][sequence][errors]")
{
    SceneConfig c;
    c.sequence.lights =
        parse_lights(YAML::Load("[{rect: [0, 0, 2, 2], gain: 2}, {rect: [30, 0, 5, 5], gain: 2}]"), "run.yaml:12");
    CHECK_THROWS_WITH(make_stimulus(c, 32, 24),
                      Contains("sequence.lights[1].rect") && Contains("run.yaml:12") && Contains("32x24"));
    CHECK_THROWS_WITH(parse_lights(YAML::Load("[{rect: [0, 0, 2, 2], gian: 2}]"), "r.yaml:2"),
                      Contains("sequence.lights[0].gian") && Contains("unknown key"));
    CHECK_THROWS_WITH(parse_lights(YAML::Load("[{rect: [0, 0, 2, 2], gain: 2, on: 5, off: 5}]"), "r"),
                      Contains("sequence.lights[0].off") && Contains("not after on = 5"));
    CHECK_THROWS_WITH(parse_lights(YAML::Load("[{rect: [0, 0, 2], gain: 2}]"), "r"),
                      Contains("sequence.lights[0].rect") && Contains("[x, y, width, height]"));
}

TEST_CASE("pan moves the crop window linearly, area-sampling sub-pixel steps", "[stimuli][sequence]")
{
    const auto dir = sehdr::testing::scratch_dir("stim-pan");
    cv::Mat_<float> m(10, 40);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 40; ++x) m(y, x) = float(x + 1);  // value = column + 1
    const auto p = (dir / "wide.exr").string();
    REQUIRE(cv::imwrite(p, m));
    SceneConfig c;
    c.file = p;
    c.units = sehdr::stimuli::SceneUnits::photocurrent;
    c.fit = sehdr::stimuli::SceneFit::crop;
    c.sequence.pan = parse_pan(YAML::Load("{from: [0, 0], to: [30, 0], frames: [0, 20]}"), "t");
    const auto src = make_stimulus(c, 10, 10);
    CHECK(src->frame(0, 0.1).photocurrent_a(0, 0) == 1.0);
    CHECK(src->frame(20, 0.1).photocurrent_a(5, 9) == 40.0);
    CHECK(src->frame(25, 0.1).photocurrent_a(5, 9) == 40.0);        // held after the end
    CHECK(src->frame(1, 0.1).photocurrent_a(0, 0) == Approx(2.5));  // offset 1.5: mean of columns 1..2 (+1)
    c.fit = sehdr::stimuli::SceneFit::resize;
    CHECK_THROWS_WITH(make_stimulus(c, 10, 10), Contains("sequence.pan") && Contains("scene.fit = crop"));
    c.fit = sehdr::stimuli::SceneFit::crop;
    c.sequence.pan = parse_pan(YAML::Load("{from: [0, 0], to: [30.5, 0], frames: [0, 20]}"), "run.yaml:20");
    CHECK_THROWS_WITH(make_stimulus(c, 10, 10),
                      Contains("sequence.pan.to") && Contains("run.yaml:20") && Contains("40x10"));
}

TEST_CASE("pan over a builtin scene generates a scene that holds the path", "[stimuli][sequence]")
{
    SceneConfig c;
    c.fit = sehdr::stimuli::SceneFit::crop;
    c.sequence.pan = parse_pan(YAML::Load("{from: [0, 0], to: [64, 0], frames: [0, 8]}"), "t");
    const auto src = make_stimulus(c, 64, 48);
    // Frame 8's window starts where frame 0's ended: its first column is new content.
    const auto a = src->frame(0, 0.1).photocurrent_a, b = src->frame(4, 0.1).photocurrent_a;
    CHECK(b(20, 0) == a(20, 32));  // moved 32 px in 4 frames
}

TEST_CASE("a spot peaks at its centre pixel and adds peak/p0^2 in total", "[stimuli][sequence]")
{
    cv::Mat_<double> plane(40, 40, 0.0);
    Spot s;
    s.x0 = s.x1 = 20;
    s.y0 = s.y1 = 15;
    s.f0 = 0;
    s.f1 = std::numeric_limits<int>::max();
    s.sigma_px = 1.5;
    s.peak_a = 1e-9;
    add_spot(plane, s, 0);
    double mx;
    cv::Point at;
    cv::minMaxLoc(plane, nullptr, &mx, nullptr, &at);
    CHECK(mx == Approx(1e-9).epsilon(1e-14));
    CHECK(at == cv::Point(20, 15));
    const double p0 = std::erf(0.5 / (std::sqrt(2.0) * 1.5));
    CHECK(stimuli_test::plane_sum(plane) == Approx(1e-9 / (p0 * p0)).epsilon(1e-9));
    CHECK(plane(15, 19) == Approx(plane(15, 21)).epsilon(1e-14));  // symmetric
}

TEST_CASE("a moving spot travels linearly and is absent outside its frames", "[stimuli][sequence]")
{
    SceneConfig c;
    c.sequence.spots =
        parse_spots(YAML::Load("[{from: [10, 10], to: [50, 30], frames: [2, 6], sigma: 1, peak: 1e-6}]"), "t");
    const auto src = make_stimulus(c, 64, 48);
    const auto base = src->frame(0, 0.1).photocurrent_a;
    CHECK(stimuli_test::identical(src->frame(1, 0.1).photocurrent_a, base));
    CHECK(stimuli_test::identical(src->frame(7, 0.1).photocurrent_a, base));
    const auto f4 = src->frame(4, 0.1).photocurrent_a;
    cv::Point at;
    cv::minMaxLoc(cv::Mat(f4 - base), nullptr, nullptr, nullptr, &at);
    CHECK(at == cv::Point(30, 20));  // halfway
    CHECK(f4(20, 30) - base(20, 30) == Approx(1e-6).epsilon(1e-12));
    CHECK_THROWS_WITH(parse_spots(YAML::Load("[{from: [1, 1], to: [2, 2], peak: 1}]"), "r.yaml:7"),
                      Contains("sequence.spots[0].frames") && Contains("r.yaml:7"));
    CHECK_THROWS_WITH(parse_spots(YAML::Load("[{from: [1, 1], peak: 1, sigma: 0}]"), "r"),
                      Contains("sequence.spots[0].sigma"));
}

TEST_CASE("flicker through make_stimulus advances its phase by the frame period", "[stimuli][sequence][flicker]")
{
    SceneConfig c;
    c.sequence.flicker = Flicker{1.0, 100.0, 8, 0.0};
    c.sequence.frame_period_s = 0.0125;  // 1.25 flicker periods per frame
    const auto src = make_stimulus(c, 32, 24);
    const auto g0 = src->frame(0, 0.01).gain, g1 = src->frame(1, 0.01).gain;
    CHECK(g0 == flicker_segments(c.sequence.flicker, 0.0, 0.01));
    CHECK(g1 == flicker_segments(c.sequence.flicker, 0.0125, 0.01));
    CHECK(g0.size() == 8);
    CHECK(g1.front().gain == Approx(g0[2].gain).epsilon(1e-9));  // quarter period later = 2 of 8 segments
    // frame_period 0: frames start every t_max.
    c.sequence.frame_period_s = 0.0;
    CHECK(make_stimulus(c, 32, 24)->frame(3, 0.02).gain == flicker_segments(c.sequence.flicker, 0.06, 0.02));
}

TEST_CASE("sequences are bit-identical per seed and differ between seeds", "[stimuli][sequence][determinism]")
{
    SceneConfig c;
    c.sequence.illumination = parse_illumination(YAML::Load("{interpolation: log, keys: [[0, 1], [9, 100]]}"), "t");
    c.sequence.spots = parse_spots(YAML::Load("[{from: [3, 3], to: [60, 40], frames: [0, 9], peak: 1e-9}]"), "t");
    c.sequence.flicker.depth = 0.5;
    const auto a = make_stimulus(c, 64, 48), b = make_stimulus(c, 64, 48);
    c.seed = 2;
    const auto d = make_stimulus(c, 64, 48);
    for (int k : {0, 4, 9}) {
        const auto fa = a->frame(k, 0.1), fb = b->frame(k, 0.1), fd = d->frame(k, 0.1);
        CHECK(stimuli_test::identical(fa.photocurrent_a, fb.photocurrent_a));
        CHECK(fa.gain == fb.gain);
        CHECK_FALSE(stimuli_test::identical(fa.photocurrent_a, fd.photocurrent_a));
    }
}

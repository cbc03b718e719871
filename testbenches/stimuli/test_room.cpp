// builtin:room, the default scene: span, texture, layout, determinism, and the
// default make_stimulus path.
#include <catch2/catch.hpp>

#include <cmath>

#include "sc_test_support.hpp"
#include "stimuli/builtin_scenes.hpp"
#include "stimuli/stimulus.hpp"

using namespace sehdr::stimuli;

namespace {

cv::Rect probe(const NormRect& r, int w, int h)
{
    const int x0 = int(std::ceil(r.u0 * w)), y0 = int(std::ceil(r.v0 * h));
    const int x1 = int(std::floor(r.u1 * w)), y1 = int(std::floor(r.v1 * h));
    return {x0, y0, x1 - x0, y1 - y0};
}

double cov(const cv::Mat_<double>& m)
{
    cv::Scalar mean, sd;
    cv::meanStdDev(m, mean, sd);
    return sd[0] / mean[0];
}

// Mean |neighbour difference| / mean: texture at the pixel scale, which a
// smooth gradient or a flat patch does not have.
double local_contrast(const cv::Mat_<double>& m)
{
    double s = 0.0, n = 0.0;
    for (int y = 0; y < m.rows; ++y)
        for (int x = 0; x + 1 < m.cols; ++x) s += std::fabs(m(y, x + 1) - m(y, x)), n += 1.0;
    return (s / n) / cv::mean(m)[0];
}

bool identical(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("room spans at least 100 dB from its darkest to its brightest pixel", "[stimuli][room]")
{
    for (auto [w, h] : {std::pair{320, 240}, std::pair{640, 480}, std::pair{1920, 1080}}) {
        const cv::Mat_<double> r = room_scene(w, h, 1);
        INFO(w << "x" << h);
        double mn, mx;
        cv::minMaxLoc(r, &mn, &mx);
        CHECK(mn > 0.0);
        CHECK(span_db(r) >= 100.0);
        CHECK(span_db(r) <= 140.0);
        // Not carried by a few outliers: the 0.1 %..99.9 % span is still > 100 dB.
        CHECK(span_db_quantile(r, 0.001, 0.999) > 100.0);
    }
}

TEST_CASE("room is mostly dim with a window 100x to 1e5x brighter than the room", "[stimuli][room]")
{
    const int w = 320, h = 240;
    const cv::Mat_<double> r = room_scene(w, h, 1);
    const cv::Rect win = probe(kRoomWindow, w, h);
    cv::Mat_<unsigned char> mask(h, w, (unsigned char)1);
    mask(win).setTo(0);
    const double room_median = [&] {
        std::vector<double> v;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (mask(y, x)) v.push_back(r(y, x));
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
    }();
    const double sky = cv::mean(r(probe(kRoomSkyProbe, w, h)))[0];
    CHECK(sky / room_median > 100.0);
    CHECK(sky / room_median < 1e5);
    // Most pixels dim (below 1/100 of the sky), a sizable share bright.
    const double dim = double(cv::countNonZero(r < sky / 100.0)) / double(r.total());
    const double bright = double(cv::countNonZero(r > sky / 30.0)) / double(r.total());
    CHECK(dim > 0.7);
    CHECK(bright > 0.08);
}

TEST_CASE("room has texture in its dark and its bright parts", "[stimuli][room]")
{
    const int w = 320, h = 240;
    const cv::Mat_<double> r = room_scene(w, h, 1);
    const cv::Mat_<double> floor = r(probe(kRoomFloorProbe, w, h));
    const cv::Mat_<double> shelf = r(probe(kRoomShelfProbe, w, h));
    const cv::Mat_<double> sky = r(probe(kRoomSkyProbe, w, h));
    const cv::Mat_<double> window = r(probe(kRoomWindow, w, h));
    CHECK(cv::mean(floor)[0] < 10.0);  // these probes really are the dark part
    CHECK(cv::mean(shelf)[0] < 10.0);
    CHECK(cov(floor) > 0.15);
    CHECK(cov(shelf) > 0.5);
    CHECK(local_contrast(floor) > 0.03);
    CHECK(cov(sky) > 0.05);
    CHECK(cov(window) > 0.4);
    CHECK(local_contrast(window) > 0.05);
}

TEST_CASE("room is bit-identical for a seed and differs between seeds", "[stimuli][room][determinism]")
{
    const auto a = room_scene(320, 240, 7), b = room_scene(320, 240, 7), c = room_scene(320, 240, 8);
    CHECK(identical(a, b));
    CHECK_FALSE(identical(a, c));
    // A different seed changes texture, not the layout: spans stay similar.
    CHECK(std::fabs(span_db(a) - span_db(c)) < 6.0);
}

TEST_CASE("room keeps its layout across resolutions", "[stimuli][room]")
{
    // Same probe means within 15 % at QVGA and 4x the resolution.
    const auto small = room_scene(320, 240, 1), large = room_scene(1280, 960, 1);
    for (const NormRect& p : {kRoomSkyProbe, kRoomFloorProbe, kRoomShelfProbe}) {
        const double a = cv::mean(small(probe(p, 320, 240)))[0], b = cv::mean(large(probe(p, 1280, 960)))[0];
        CHECK(a / b == Approx(1.0).epsilon(0.15));
    }
}

TEST_CASE("default stimulus is builtin:room at the mean photocurrent with constant gain", "[stimuli][room]")
{
    const SceneConfig cfg;
    CHECK(cfg.file == "builtin:room");
    CHECK(cfg.units == sehdr::stimuli::SceneUnits::relative);
    CHECK(cfg.mean_photocurrent_a == 1.5e-12);
    const auto src = make_stimulus(cfg, 320, 240);
    CHECK(src->width() == 320);
    CHECK(src->height() == 240);
    const FrameStimulus f = src->frame(0, 0.1);
    REQUIRE(f.photocurrent_a.rows == 240);
    REQUIRE(f.photocurrent_a.cols == 320);
    CHECK(cv::mean(f.photocurrent_a)[0] == Approx(1.5e-12).epsilon(1e-12));
    double mn, mx;
    cv::minMaxLoc(f.photocurrent_a, &mn, &mx);
    CHECK(mn > 0.0);
    CHECK(std::isfinite(mx));
    REQUIRE(f.gain.size() == 1);
    CHECK(f.gain[0].t_start_s == 0.0);
    CHECK(f.gain[0].gain == 1.0);
    // The same frame again, and a later frame of a still scene: identical.
    CHECK(identical(f.photocurrent_a, src->frame(0, 0.1).photocurrent_a));
    CHECK(identical(f.photocurrent_a, src->frame(5, 0.1).photocurrent_a));
    CHECK(src->describe().find("builtin:room") != std::string::npos);
}

TEST_CASE("room in luminance units gives physical photocurrents", "[stimuli][room][radiometry]")
{
    SceneConfig cfg;
    cfg.units = sehdr::stimuli::SceneUnits::luminance;
    const auto f = make_stimulus(cfg, 320, 240)->frame(0, 0.1);
    const cv::Mat_<double> l = room_scene(320, 240, cfg.seed);
    // Per-pixel factor: q·QE·FF·p²·K·π·T/(4N²) with the defaults (hand value below).
    const double k = 1.602176634e-19 * 0.5 * 0.25 * (19.6e-6 * 19.6e-6) *
                     (555e-9 / (683.0 * 6.62607015e-34 * 299792458.0)) * M_PI * 0.9 / 16.0;
    CHECK(k == Approx(5.5616e-15).epsilon(1e-4));
    CHECK(f.photocurrent_a(100, 100) == Approx(k * l(100, 100)).epsilon(1e-14));
}

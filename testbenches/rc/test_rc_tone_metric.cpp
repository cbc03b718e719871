// The image-level metric of incomplete redistribution (tone_curve_nonglobality)
// and the settle time the SystemC wiring uses to end a pulse's RC transient.
#include "rc/mismatch_redistributor.hpp"
#include "rc/rc_redistributor.hpp"
#include "tone_curve_metric.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr::rc;
using namespace sehdr::rc::testing;

namespace {
cv::Mat_<double> levels_plane(int w, int h)
{
    // Four photocurrent levels, each repeated all over the array.
    cv::Mat_<double> I(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) I(y, x) = 1e-14 * std::pow(10.0, double((x + 2 * y) % 4));
    return I;
}
}  // namespace

TEST_CASE("a global tone curve has zero non-globality, any curve", "[rc][metric]")
{
    const auto I = levels_plane(17, 11);
    cv::Mat_<double> v(I.size());
    for (int y = 0; y < I.rows; ++y)
        for (int x = 0; x < I.cols; ++x) v(y, x) = 1.5 - 0.2 * std::log10(I(y, x) / 1e-15);
    const auto m = tone_curve_nonglobality(v, I);
    CHECK(m.rms == 0.0);
    CHECK(m.max_spread == 0.0);
    CHECK(m.groups == 4);
    CHECK(m.pixels == 17 * 11);
}

TEST_CASE("non-globality is the RMS deviation from each photocurrent group's mean", "[rc][metric]")
{
    const auto I = levels_plane(8, 8);
    cv::Mat_<double> v(I.size(), 0.0);
    // Left half +d, right half −d inside every group: rms = d, spread = 2d.
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) v(y, x) = std::log10(I(y, x)) + (x < 4 ? 0.01 : -0.01);
    const auto m = tone_curve_nonglobality(v, I);
    CHECK(m.rms == Approx(0.01).epsilon(1e-9));
    CHECK(m.max_spread == Approx(0.02).epsilon(1e-9));
    CHECK(m.max_abs_dev == Approx(0.01).epsilon(1e-9));
    // Nearly equal photocurrents group with a tolerance, and singletons are ignored.
    cv::Mat_<double> I2 = I.clone();
    I2(0, 0) *= 1.0 + 1e-6;
    CHECK(tone_curve_nonglobality(v, I2).pixels == 63);
    CHECK(tone_curve_nonglobality(v, I2, 1e-5).pixels == 64);
    CHECK_THROWS_AS(tone_curve_nonglobality(v, cv::Mat_<double>(3, 3, 1.0)), std::invalid_argument);
}

TEST_CASE("settle time: a pulse that long takes the cheap path, a shorter one does not", "[rc][settle]")
{
    const int w = 24, h = 16;
    RcRedistributor rc(w, h, 10e3, 20e-15);
    cv::Mat_<double> va(h, w), slew(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            va(y, x) = 1.0 + 0.3 * ((x * 7 + y * 3) % 5) / 4.0;
            slew(y, x) = x < w / 2 ? 500.0 : 5.0;
        }
    const double ts = rc.settle_time_s(va, slew, 1.0);
    // τ_slow·ln(‖u‖₂ / 1e-12 V): a few tens of τ_slow.
    CHECK(ts > 20 * rc.tau_slow_s());
    CHECK(ts < 40 * rc.tau_slow_s());
    cv::Mat_<double> a = va.clone(), b = va.clone();
    rc.apply(a, slew, 1.0, ts);
    CHECK(rc.last_pulse_took_cheap_path());
    rc.apply(b, slew, 1.0, 0.9 * ts);
    CHECK_FALSE(rc.last_pulse_took_cheap_path());
    // Settled: mean ramp plus the quasi-static pattern, whose amplitude is reported.
    const double mean_a = cv::mean(slew)[0];
    const double amp = rc.quasi_static_amplitude_v(slew, 1.0);
    CHECK(amp > 0.0);
    const double m0 = cv::mean(va)[0];
    double worst = 0.0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) worst = std::max(worst, std::abs(a(y, x) - (m0 - mean_a * ts)));
    CHECK(worst == Approx(amp).epsilon(1e-9));
    // An already settled field needs no time.
    CHECK(rc.settle_time_s(a, slew, 1.0) < 2 * rc.tau_slow_s());
}

TEST_CASE("mismatched settle time: a pulse that long takes the cheap path", "[rc][settle][mismatch]")
{
    const int w = 10, h = 8;
    auto c = make_c_a_plane(w, h, 20e-15, 0.02, 3);
    MismatchedRcRedistributor rc(c, make_conductances(w, h, 10e3, 0.05, 3));
    cv::Mat_<double> va(h, w), slew(h, w);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            va(y, x) = 1.2 + 0.1 * ((x + y) % 3);
            slew(y, x) = 100.0 + 10.0 * x;
        }
    const double ts = rc.settle_time_s(va, slew, 1.0);
    CHECK(ts > rc.tau_slow_bound_s());
    cv::Mat_<double> a = va.clone();
    rc.apply(a, slew, 1.0, ts);
    CHECK(rc.last_pulse_took_cheap_path());
    cv::Mat_<double> b = va.clone();
    rc.apply(b, slew, 1.0, 0.8 * ts);
    CHECK_FALSE(rc.last_pulse_took_cheap_path());
}

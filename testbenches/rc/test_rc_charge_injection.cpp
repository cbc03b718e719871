// Charge injection at switch opening: the 4:3:2 border pattern, the random
// part's statistics, and charge bookkeeping with mismatched C_a.
#include "rc/charge_injection.hpp"
#include "rc/mismatch_redistributor.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace sehdr::rc;

TEST_CASE("charge injection: interior edge and corner nodes get 4 3 and 2 switch charges")
{
    const int w = 7, h = 5;
    const double c = 10e-15, q = -0.1e-15;
    const cv::Mat_<double> dv = charge_injection_dv(w, h, c, {q, 0.0, 1});
    const double per_switch = q / c;  // −10 mV at 10 fF
    CHECK(dv(2, 3) == Approx(4 * per_switch));
    CHECK(dv(0, 3) == Approx(3 * per_switch));
    CHECK(dv(2, 0) == Approx(3 * per_switch));
    CHECK(dv(h - 1, 3) == Approx(3 * per_switch));
    CHECK(dv(2, w - 1) == Approx(3 * per_switch));
    for (auto [y, x] : {std::pair{0, 0}, std::pair{0, w - 1}, std::pair{h - 1, 0}, std::pair{h - 1, w - 1}})
        CHECK(dv(y, x) == Approx(2 * per_switch));
    // So the border sits +10 mV (edge) and +20 mV (corner) above the interior.
    CHECK(dv(0, 3) - dv(2, 3) == Approx(0.01));
    CHECK(dv(0, 0) - dv(2, 3) == Approx(0.02));
    const cv::Mat_<int> n = switch_count(w, h);
    CHECK(cv::sum(n)[0] == 2 * ((w - 1) * h + (h - 1) * w));  // each switch has 2 ends
}

TEST_CASE("charge injection random part: sigma sqrt(n_switches)/C per node - seeded and shared by both ends")
{
    const int w = 300, h = 200;
    const double c = 20e-15, sigma = 0.01e-15;
    const cv::Mat_<double> a = charge_injection_dv(w, h, c, {0.0, sigma, 5});
    const cv::Mat_<double> b = charge_injection_dv(w, h, c, {0.0, sigma, 5});
    const cv::Mat_<double> d = charge_injection_dv(w, h, c, {0.0, sigma, 6});
    CHECK(cv::norm(a, b, cv::NORM_INF) == 0.0);
    CHECK(cv::norm(a, d, cv::NORM_INF) > 0.0);
    cv::Scalar mean, sd;
    const cv::Mat_<double> interior = a(cv::Rect(1, 1, w - 2, h - 2));
    cv::meanStdDev(interior, mean, sd);
    CHECK(sd[0] == Approx(2.0 * sigma / c).epsilon(0.02));  // √4 switches
    CHECK(std::abs(mean[0]) < 5.0 * 2.0 * sigma / c / std::sqrt(interior.total() / 4.0));
    // Neighbours share a switch: correlation 1/4 between horizontal neighbours.
    const cv::Mat_<double> l = a(cv::Rect(1, 1, w - 3, h - 2)), r = a(cv::Rect(2, 1, w - 3, h - 2));
    const double corr = l.dot(r) / std::sqrt(l.dot(l) * r.dot(r));
    CHECK(corr == Approx(0.25).margin(0.02));
}

TEST_CASE("charge injection with mismatched C_a deposits the same charge: dV times C is the switch charge")
{
    const int w = 6, h = 5;
    const cv::Mat_<double> c = make_c_a_plane(w, h, 20e-15, 0.05, 9);
    const double q = -0.1e-15;
    const cv::Mat_<double> dv = charge_injection_dv(c, {q, 0.0, 1});
    const cv::Mat_<int> n = switch_count(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) CHECK(dv(y, x) * c(y, x) == Approx(n(y, x) * q));
}

// The m / C_a rule: the small photodiode's capacitance follows its area
// (pixel.c_a = c_px / m) unless pixel.c_a is given; a given value that
// contradicts it is kept, with a warning naming the keys.
#include "config/sim_config.hpp"
#include "kernels/closed_form.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace sehdr;
using namespace sehdr::config;
using Catch::Contains;

namespace {

// Vpx of one tuned frame of a graded scene (closed form) for a configuration.
cv::Mat_<double> frame_vpx(const CoreConfig& c)
{
    cv::Mat_<double> I(4, 16);
    for (int i = 0; i < int(I.total()); ++i) I(i / 16, i % 16) = 1e-14 * std::pow(1.5, i);
    kernels::ClosedFormInput in;
    in.i_px_a = I;
    in.e = electrical_params(c);
    in.e.v_mid_v = uniform_threshold_v(c);
    in.t_adj_s = 4e-3;
    in.t_max_s = c.sequencer.t_max_s;
    in.pulse_width_s = c.switches.pulse_width_s;
    return kernels::closed_form_frame(in).vpx_v;
}

bool same(const cv::Mat_<double>& a, const cv::Mat_<double>& b)
{
    return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE("m/C_a rule: the defaults are consistent and unchanged", "[config][c_a]")
{
    Registry r;
    CoreConfig c;
    register_core_params(r, c);
    CHECK(c.pixel.c_a_f == 20e-15);
    CHECK(c.pixel.c_a_f == c.pixel.c_px_f / c.pixel.m);
    CHECK(c_a_rule_warning(c).empty());
}

TEST_CASE("m/C_a rule: C_a follows c_px/m until it is given, in any order", "[config][c_a]")
{
    {
        Registry r;
        CoreConfig c;
        register_core_params(r, c);
        r.set("pixel.m", "4", "--set");
        CHECK(c.pixel.c_a_f == Approx(5e-15).epsilon(1e-15));
        r.set("pixel.c_px", "40e-15", "--set");
        CHECK(c.pixel.c_a_f == Approx(10e-15).epsilon(1e-15));
        CHECK(c_a_rule_warning(c).empty());
    }
    {
        // Given first, then m: the given value stays (and is flagged).
        Registry r;
        CoreConfig c;
        register_core_params(r, c);
        r.set("pixel.c_a", "20e-15", "--set");
        r.set("pixel.m", "4", "--set");
        CHECK(c.pixel.c_a_f == 20e-15);
        const auto w = c_a_rule_warning(c);
        CHECK_THAT(w, Contains("pixel.c_a") && Contains("pixel.c_px") && Contains("pixel.m"));
        CHECK_THAT(w, Contains("0.25 times"));
    }
    {
        // Given and consistent: no warning.
        Registry r;
        CoreConfig c;
        register_core_params(r, c);
        r.load_yaml_text("pixel:\n  m: 4\n  c_a: 5.0e-15\n", "t.yaml");
        CHECK(c.pixel.c_a_given);
        CHECK(c_a_rule_warning(c).empty());
    }
}

TEST_CASE("m/C_a rule: m = 4 alone is the m = 1 pixel (proportional capacitance), bit for bit", "[config][c_a]")
{
    // Va slews at I/(m C_a): with C_a = c_px/m the same as m = 1, so the
    // frame is the same; keeping C_a = 20 fF (given) makes Va 4x slower.
    Registry r1, r4, r4g;
    CoreConfig c1, c4, c4g;
    register_core_params(r1, c1);
    register_core_params(r4, c4);
    register_core_params(r4g, c4g);
    r4.set("pixel.m", "4", "--set");
    r4g.set("pixel.m", "4", "--set");
    r4g.set("pixel.c_a", "20e-15", "--set");
    const auto v1 = frame_vpx(c1), v4 = frame_vpx(c4), v4g = frame_vpx(c4g);
    CHECK(same(v1, v4));
    CHECK(!same(v1, v4g));
    // A 4x slower Va reaches the threshold later: more integration, lower Vpx.
    CHECK(cv::sum(v4g)[0] < cv::sum(v1)[0]);
    CHECK(!c_a_rule_warning(c4g).empty());
}

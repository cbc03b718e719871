// The open stretch advanced ahead (photodiode_array::advance_open_ahead,
// docs/models/switch_off_leakage.md section 4), driven by direct calls on two
// arrays (no simulation): one advanced ahead at every GL_EN falling edge with
// watched nodes, one lazy as without probes.  The planes must be bit for bit
// the same at every pass, the watched nodes' tracks must end on the planes'
// values there, and a stretch that ends otherwise than announced is undone.
#include "app/full_config.hpp"
#include "config/param_registry.hpp"
#include "sc/photodiode_array.hpp"
#include "switches/switch_factory.hpp"

#include <catch2/catch.hpp>

#include <cstring>

using namespace sehdr;

namespace {

template <class T>
bool same(const cv::Mat_<T>& a, const cv::Mat_<T>& b)
{
    return a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * sizeof(T)) == 0;
}

bool same_planes(const sc::photodiode_array& a, const sc::photodiode_array& b)
{
    const auto &p = a.planes(), &q = b.planes();
    return same(p.va_v, q.va_v) && same(p.q_s, q.q_s) && same(p.on, q.on) && same(p.tint_s, q.tint_s);
}

cv::Mat_<double> spots(int w, int h)
{
    cv::Mat_<double> I(h, w, 2e-14);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (x % 6 < 2 && y % 5 < 2) I(y, x) = 2e-11;
    return I;
}

}  // namespace

TEST_CASE("Open stretch advanced ahead: planes bit for bit the lazy pass's, tracks end on the planes, undo",
          "[leakage][probes]")
{
    const int W = 13, H = 9;
    config::Registry reg;
    app::FullConfig cfg;
    app::register_all(reg, cfg);
    cfg.core.array.width = W;
    cfg.core.array.height = H;
    cfg.rc.off.r_off_ohm = 1e12;
    const double t_max = 20e-3, t_adj = 5.6e-3, pw = 10e-6;
    const std::vector<stimuli::GainSegment> gain = {{0.0, 1.0}, {7.0e-3, 0.6}, {12.5e-3, 1.4}};
    const switches::NodeGrid grid{W, H, cfg.core.pixel.c_a_f, {}, cfg.core.pixel.va_floor_v};
    const auto m_ahead = switches::make_switch_model(switches::Kind::ideal, grid, cfg.rc, false);
    const auto m_lazy = switches::make_switch_model(switches::Kind::ideal, grid, cfg.rc, false);
    REQUIRE(m_ahead->acts_when_open());
    sc::photodiode_array ahead("ahead", W, H), lazy("lazy", W, H);
    ahead.set_open_model(m_ahead.get());
    lazy.set_open_model(m_lazy.get());
    const std::vector<cv::Point> nodes = {{0, 0}, {2, 1}, {6, 4}, {12, 8}, {3, 3}};
    ahead.set_watched_nodes(nodes);
    int passes_checked = 0, ramps_seen = 0;
    ahead.on_planes_advanced = [&] { ++passes_checked; };
    const cv::Mat_<double> I = spots(W, H);
    for (auto* a : {&ahead, &lazy}) {
        a->params = config::derive(cfg.core);
        a->begin_frame({I, gain}, t_max, false);
    }
    // The schedule: pulses at k*T_adj of width pw; the third stretch is announced
    // too long (as if a rising edge came early): it must be undone.
    std::vector<double> rises;
    for (double t = t_adj; t < t_max; t += t_adj) rises.push_back(t);
    auto check_tracks = [&](double t_end) {
        const auto* tr = ahead.open_tracks();
        REQUIRE(tr);
        REQUIRE(tr->size() == nodes.size());
        for (std::size_t k = 0; k < nodes.size(); ++k) {
            const auto& R = (*tr)[k].ramps;
            REQUIRE_FALSE(R.empty());
            ramps_seen += int(R.size());
            CHECK(R.back().t0_s + R.back().h_s == Approx(t_end).epsilon(1e-12));
            for (std::size_t i = 1; i < R.size(); ++i) CHECK(R[i].v0_v == R[i - 1].v1_v);
        }
    };
    auto end_values = [&]() {
        std::vector<std::array<double, 3>> v;
        for (const auto& t : *ahead.open_tracks())
            v.push_back({t.ramps.back().v1_v, t.ramps.back().q1_s, t.ramps.back().on1 ? 1.0 : 0.0});
        return v;
    };
    auto planes_at_nodes = [&]() {
        std::vector<std::array<double, 3>> v;
        v.reserve(nodes.size());
        for (const auto& n : nodes)
            v.push_back(
                {ahead.planes().va_v(n.y, n.x), ahead.planes().q_s(n.y, n.x), double(ahead.planes().on(n.y, n.x))});
        return v;
    };
    // Gain breakpoints as sensor_chip::gain_breakpoint calls them.
    std::size_t next_gain = 1;
    auto splits_until = [&](double t) {
        for (; next_gain < gain.size() && gain[next_gain].t_start_s < t; ++next_gain)
            for (auto* a : {&ahead, &lazy}) a->split(gain[next_gain].t_start_s);
    };
    REQUIRE(ahead.advance_open_ahead(rises[0]));
    check_tracks(rises[0]);
    for (std::size_t k = 0; k < rises.size(); ++k) {
        splits_until(rises[k]);
        const auto tracked = end_values();
        for (auto* a : {&ahead, &lazy}) a->connect(rises[k]);
        CHECK(same_planes(ahead, lazy));
        if (k != 2) CHECK(tracked == planes_at_nodes());  // exactly the planes' values at the pass
        const double tf = std::min(rises[k] + pw, t_max);
        for (auto* a : {&ahead, &lazy}) a->disconnect(tf);
        const double t_end = k + 1 < rises.size() ? rises[k + 1] : t_max;
        const bool wrong = k == 1;  // announce the end 0.1 ms late: the edge then comes "early"
        REQUIRE(ahead.advance_open_ahead(wrong ? t_end + 1e-4 : t_end));
        check_tracks(wrong ? t_end + 1e-4 : t_end);
    }
    splits_until(t_max);
    const auto tracked = end_values();
    const cv::Mat_<double> va = ahead.finish(t_max).clone(), vl = lazy.finish(t_max).clone();
    CHECK(same(va, vl));
    CHECK(same_planes(ahead, lazy));
    CHECK(tracked == planes_at_nodes());
    CHECK(ahead.passes_run() == lazy.passes_run());
    CHECK(ahead.activity().buffer_toggles == lazy.activity().buffer_toggles);
    CHECK(ahead.activity().sharing_loss_j == lazy.activity().sharing_loss_j);
    const auto *sa = m_ahead->open_stats(), *sl = m_lazy->open_stats();
    CHECK(sa->substeps == sl->substeps);
    CHECK(sa->va_bound_v == sl->va_bound_v);
    CHECK(sa->clipped_charge_c == sl->clipped_charge_c);
    CHECK(same(sa->q_error_s, sl->q_error_s));
    CHECK(ahead.open_ahead_counts().exact == int(rises.size()));  // every stretch but the wrong one
    CHECK(ahead.open_ahead_counts().undone == 1);
    CHECK(passes_checked == int(rises.size()) + 1);
    CHECK(ramps_seen > 20 * int(nodes.size()));  // several sub-steps per stretch at 1 TΩ
}

#include "noise/noise_model.hpp"

#include "kernels/rng.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

namespace sehdr::noise {

namespace {

using rng::CounterRng;
using rng::Stream;

// Fills a plane from f(index) in parallel; every value depends on its index only.
template <class F>
cv::Mat_<double> fill(int w, int h, F f)
{
    cv::Mat_<double> m(h, w);
    tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            double* row = m[y];
            for (int x = 0; x < w; ++x) row[x] = f(std::uint64_t(y) * std::uint64_t(w) + std::uint64_t(x), y, x);
        }
    });
    return m;
}

// Dark-current pattern: log-normal with relative sigma `dsnu` (mean 1), times
// 1 + Exp(hot_scale) for a hot pixel (probability hot_fraction).
cv::Mat_<double> dark_pattern(int w, int h, const MismatchConfig& m, Stream s_ln, Stream s_sel, Stream s_hot)
{
    const double sl = std::sqrt(std::log1p(m.dsnu * m.dsnu));
    const auto ln = CounterRng::per_frame(m.seed, s_ln), sel = CounterRng::per_frame(m.seed, s_sel),
               hot = CounterRng::per_frame(m.seed, s_hot);
    return fill(w, h, [&](std::uint64_t i, int, int) {
        double v = m.dsnu > 0 ? std::exp(sl * ln.normal(i) - 0.5 * sl * sl) : 1.0;
        if (m.hot_fraction > 0 && sel.uniform(i, 0) < m.hot_fraction)
            v *= 1.0 - m.hot_scale * std::log(hot.uniform(i, 0));
        return v;
    });
}

}  // namespace

NoiseModel::NoiseModel(const config::CoreConfig& core, const NoiseConfig& cfg, cv::Mat_<double> c_a_plane,
                       int node_width, int node_height)
    : w_(core.array.width),
      h_(core.array.height),
      nw_(node_width > 0 ? node_width : core.array.width),
      nh_(node_height > 0 ? node_height : core.array.height),
      cfg_(cfg),
      v_reset_v_(core.pixel.v_reset_v),
      vth_uniform_v_(config::uniform_threshold_v(core)),
      c_px_f_(core.pixel.c_px_f),
      c_a_uniform_f_(core.pixel.c_a_f),
      delay_s_(core.buffers.delay_s),
      noise_on_(core.effects.noise_enabled),
      mismatch_on_(core.effects.mismatch_enabled)
{
    validate_noise(cfg);
    const auto& m = cfg.mismatch;
    if (mismatch_on_) {
        if (!c_a_plane.empty()) c_a_ = c_a_plane;
        if (m.prnu > 0) {
            const auto c = CounterRng::per_frame(m.seed, Stream::prnu);
            prnu_ = fill(w_, h_, [&](std::uint64_t i, int, int) { return std::max(1.0 + m.prnu * c.normal(i), 0.0); });
        }
        if (m.ratio_sigma > 0) {
            const auto c = CounterRng::per_frame(m.seed, Stream::ratio);
            ratio_ = fill(nw_, nh_,
                          [&](std::uint64_t i, int, int) { return std::max(1.0 + m.ratio_sigma * c.normal(i), 0.0); });
        }
        if (m.threshold_sigma_v > 0) {
            const auto c = CounterRng::per_frame(m.seed, Stream::vth);
            vth_fpn_ = fill(nw_, nh_, [&](std::uint64_t i, int, int) { return m.threshold_sigma_v * c.normal(i); });
        }
    }
    if (noise_on_) {
        const auto& n = cfg.noise;
        dark_large_a_ = dark_current_at(n.dark.large_a, n.dark, n.temperature_k);
        dark_small_a_ = dark_current_at(n.dark.small_a, n.dark, n.temperature_k);
        const bool pattern = mismatch_on_ && (m.dsnu > 0 || (m.hot_fraction > 0 && m.hot_scale > 0));
        // The array lets a pixel's Va dark current follow the large one's when
        // only dark_px is given: both planes are always given together.
        if (dark_large_a_ > 0 || dark_small_a_ > 0) {
            if (pattern) {
                dark_px_ = dark_pattern(w_, h_, m, Stream::dark_px, Stream::hot_px_sel, Stream::hot_px) * dark_large_a_;
                dark_a_ = dark_pattern(nw_, nh_, m, Stream::dark_a, Stream::hot_a_sel, Stream::hot_a) * dark_small_a_;
            } else {
                dark_px_ = cv::Mat_<double>(h_, w_, dark_large_a_);
                dark_a_ = cv::Mat_<double>(nh_, nw_, dark_small_a_);
            }
        }
    }
}

double NoiseModel::va_shot_sigma_v(double vth_v, double c_a_f) const
{
    return std::sqrt(kElementaryCharge_C * std::max(v_reset_v_ - vth_v, 0.0) / c_a_f);
}

kernels::FrameEffects NoiseModel::frame(std::int64_t frame) const
{
    kernels::FrameEffects fx;
    if (!active()) return fx;
    fx.prnu_gain = prnu_;
    fx.small_ratio_gain = ratio_;
    fx.c_a_f = c_a_;
    fx.dark_px_a = dark_px_;
    fx.dark_a_a = dark_a_;
    fx.vth_offset_v = vth_fpn_;
    if (!noise_on_) return fx;

    const auto& n = cfg_.noise;
    const std::uint64_t seed = n.seed, fr = std::uint64_t(frame);
    const cv::Mat_<double> c_a = c_a_;
    const double c_a0 = c_a_uniform_f_;
    auto ca = [c_a, c_a0](int y, int x) { return c_a.empty() ? c_a0 : c_a(y, x); };
    const double kt = kBoltzmann_J_per_K * n.temperature_k;

    if (n.reset_ktc && kt > 0) {
        const auto cva = CounterRng::per_frame(seed, Stream::rst_va, fr),
                   cpx = CounterRng::per_frame(seed, Stream::rst_vpx, fr);
        fx.va_reset_noise_v =
            fill(nw_, nh_, [&](std::uint64_t i, int y, int x) { return std::sqrt(kt / ca(y, x)) * cva.normal(i); });
        const double s = std::sqrt(kt / c_px_f_);
        fx.vpx_reset_noise_v = fill(w_, h_, [&](std::uint64_t i, int, int) { return s * cpx.normal(i); });
    }
    if (n.va_shot) {
        // Threshold jitter equivalent to the Poisson spread of the charge Va
        // collects from Vrst to its threshold (one draw per pixel and frame).
        const auto c = CounterRng::per_frame(seed, Stream::va_shot, fr);
        const cv::Mat_<double> fpn = vth_fpn_;
        const double vth0 = vth_uniform_v_;
        fx.vth_offset_v = fill(nw_, nh_, [&](std::uint64_t i, int y, int x) {
            const double off = fpn.empty() ? 0.0 : fpn(y, x);
            return off + va_shot_sigma_v(vth0 + off, ca(y, x)) * c.normal(i);
        });
    }
    if (n.pulse_ktc && kt > 0) {
        auto pulse = std::make_shared<std::uint64_t>(0);
        const int w = nw_, h = nh_;
        fx.at_pulse_end = [=](cv::Mat_<double>& va) {
            // Stream per (frame, pulse): draws of pulse k never repeat those of pulse j.
            const auto c = CounterRng::per_frame(seed, rng::id(Stream::pulse_va) ^ rng::mix64(++*pulse), fr);
            tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& r) {
                for (int y = r.begin(); y != r.end(); ++y)
                    for (int x = 0; x < w; ++x)
                        va(y, x) += std::sqrt(kt / ca(y, x)) * c.normal(std::uint64_t(y) * w + x);
            });
        };
    }
    if (n.photon_shot || n.read_sigma_v > 0) {
        const bool shot = n.photon_shot;
        const double read = n.read_sigma_v, cpx = c_px_f_, delay = delay_s_;
        const auto cs = CounterRng::per_frame(seed, Stream::shot_px, fr),
                   cr = CounterRng::per_frame(seed, Stream::read, fr);
        const int w = w_, h = h_;
        fx.at_readout = [=](cv::Mat_<double>& vpx, const cv::Mat_<double>& q_s, const cv::Mat_<double>& i_px) {
            const double e_per_v = cpx / kElementaryCharge_C;
            tbb::parallel_for(tbb::blocked_range<int>(0, h, 8), [&](const tbb::blocked_range<int>& r) {
                for (int y = r.begin(); y != r.end(); ++y)
                    for (int x = 0; x < w; ++x) {
                        const std::uint64_t i = std::uint64_t(y) * w + x;
                        double dv = 0;
                        if (shot) {
                            // Mean electrons collected (the buffer delay's extra
                            // integration counted at gain 1) and their Poisson draw.
                            const double ne = i_px(y, x) * (q_s(y, x) + delay) / kElementaryCharge_C;
                            dv += (ne - cs.poisson(i, ne)) / e_per_v;
                        }
                        if (read > 0) dv += read * cr.normal(i);
                        vpx(y, x) += dv;
                    }
            });
        };
    }
    return fx;
}

}  // namespace sehdr::noise

#include "stimuli/sequence_eval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "config/param_registry.hpp"
#include "stimuli/fit.hpp"
#include "stimuli/flicker.hpp"

namespace sehdr::stimuli {

namespace {
double ramp(int frame, int f0, int f1)
{
    if (frame <= f0) return 0.0;
    if (frame >= f1) return 1.0;
    return double(frame - f0) / double(f1 - f0);
}
}  // namespace

Offset pan_offset(const Pan& p, int frame)
{
    const double t = ramp(frame, p.f0, p.f1);
    return {p.x0 + (p.x1 - p.x0) * t, p.y0 + (p.y1 - p.y0) * t};
}

Offset spot_centre(const Spot& s, int frame)
{
    const double t = s.f1 == std::numeric_limits<int>::max() ? 0.0 : ramp(frame, s.f0, s.f1);
    return {s.x0 + (s.x1 - s.x0) * t, s.y0 + (s.y1 - s.y0) * t};
}

double illumination_gain(const Illumination& il, int frame)
{
    const auto& k = il.keys;
    if (k.empty()) return 1.0;
    if (frame <= k.front().frame) return k.front().gain;
    if (frame >= k.back().frame) return k.back().gain;
    const auto it =
        std::upper_bound(k.begin(), k.end(), frame, [](int f, const IlluminationKey& key) { return f < key.frame; });
    const IlluminationKey& b = *it;
    const IlluminationKey& a = *(it - 1);
    const double t = double(frame - a.frame) / double(b.frame - a.frame);
    if (il.interpolation == Interpolation::step) return a.gain;
    if (il.interpolation == Interpolation::log) return a.gain * std::pow(b.gain / a.gain, t);
    return a.gain + (b.gain - a.gain) * t;
}

void add_spot(cv::Mat_<double>& plane, const Spot& s, int frame)
{
    if (frame < s.f0 || frame > s.f1 || s.peak_a == 0.0) return;
    const Offset c = spot_centre(s, frame);
    const double k = 1.0 / (std::sqrt(2.0) * s.sigma_px);
    const double p0 = std::erf(0.5 * k);
    const double amp = s.peak_a / (p0 * p0);
    const double reach = 6.0 * s.sigma_px + 1.0;
    const int x_lo = std::max(0, static_cast<int>(std::floor(c.x - reach)));
    const int x_hi = std::min(plane.cols - 1, static_cast<int>(std::ceil(c.x + reach)));
    const int y_lo = std::max(0, static_cast<int>(std::floor(c.y - reach)));
    const int y_hi = std::min(plane.rows - 1, static_cast<int>(std::ceil(c.y + reach)));
    if (x_lo > x_hi || y_lo > y_hi) return;
    // Pixel-integrated 1-D profiles: ½[erf((x+½−c)k) − erf((x−½−c)k)].
    std::vector<double> px(x_hi - x_lo + 1), py(y_hi - y_lo + 1);
    for (int x = x_lo; x <= x_hi; ++x)
        px[x - x_lo] = 0.5 * (std::erf((x + 0.5 - c.x) * k) - std::erf((x - 0.5 - c.x) * k));
    for (int y = y_lo; y <= y_hi; ++y)
        py[y - y_lo] = 0.5 * (std::erf((y + 0.5 - c.y) * k) - std::erf((y - 0.5 - c.y) * k));
    for (int y = y_lo; y <= y_hi; ++y) {
        double* row = plane[y];
        for (int x = x_lo; x <= x_hi; ++x) row[x] += amp * px[x - x_lo] * py[y - y_lo];
    }
}

void validate_sequence_geometry(const SequenceSpec& seq, int width, int height)
{
    for (std::size_t i = 0; i < seq.lights.size(); ++i) {
        const RegionLight& l = seq.lights[i];
        if (l.x < 0 || l.y < 0 || l.x + l.w > width || l.y + l.h > height)
            throw config::ConfigError(
                fmt::format("sequence.lights[{}].rect ({}): [{}, {}, {}, {}] is not inside the {}x{} array", i,
                            l.origin, l.x, l.y, l.w, l.h, width, height));
    }
}

std::string describe_sequence(const SequenceSpec& seq)
{
    std::string d;
    const auto add = [&](const std::string& s) { d += (d.empty() ? "; sequence: " : ", ") + s; };
    if (!seq.files.paths.empty())
        add(fmt::format("{} files ({} after end)", seq.files.paths.size(), name(seq.after_end)));
    if (!seq.illumination.keys.empty())
        add(fmt::format("{} illumination keys ({})", seq.illumination.keys.size(),
                        name(seq.illumination.interpolation)));
    if (!seq.lights.empty()) add(fmt::format("{} region lights", seq.lights.size()));
    if (!seq.spots.empty()) add(fmt::format("{} spots", seq.spots.size()));
    if (seq.pan.enabled)
        add(fmt::format("pan ({}, {}) -> ({}, {}) over frames {}-{}", seq.pan.x0, seq.pan.y0, seq.pan.x1, seq.pan.y1,
                        seq.pan.f0, seq.pan.f1));
    if (seq.flicker.depth > 0.0)
        add(fmt::format("flicker {} Hz depth {} ({} segments/period)", seq.flicker.frequency_hz, seq.flicker.depth,
                        seq.flicker.segments));
    return d;
}

namespace {

class SequenceSource final : public StimulusSource {
public:
    SequenceSource(std::vector<cv::Mat_<double>> planes, SequenceSpec seq, int w, int h, std::string desc)
        : planes_(std::move(planes)), seq_(std::move(seq)), w_(w), h_(h), desc_(std::move(desc))
    {}
    int width() const override { return w_; }
    int height() const override { return h_; }
    std::string describe() const override { return desc_; }

    FrameStimulus frame(int index, double t_max_s) const override
    {
        if (index < 0) throw std::invalid_argument(fmt::format("stimulus frame index {} is negative", index));
        const int n = static_cast<int>(planes_.size());
        const int b = index < n ? index : (seq_.after_end == AfterEnd::hold ? n - 1 : index % n);
        FrameStimulus fs;
        const double g = illumination_gain(seq_.illumination, index);
        bool changed = g != 1.0 || !seq_.spots.empty();
        for (const RegionLight& l : seq_.lights) changed |= index >= l.on && (l.off < 0 || index < l.off);
        if (seq_.pan.enabled) {
            const Offset o = pan_offset(seq_.pan, index);
            fs.photocurrent_a = window_area(planes_[b], o.x, o.y, w_, h_);
        } else {
            // A frame left as loaded shares the plane (callers only read it): a
            // still scene costs no copy per frame.
            fs.photocurrent_a = changed ? planes_[b].clone() : planes_[b];
        }
        if (g != 1.0) fs.photocurrent_a *= g;
        for (const RegionLight& l : seq_.lights)
            if (index >= l.on && (l.off < 0 || index < l.off))
                fs.photocurrent_a(cv::Rect(l.x, l.y, l.w, l.h)) *= l.gain;
        for (const Spot& s : seq_.spots) add_spot(fs.photocurrent_a, s, index);
        // Gains and spots multiply: a product can still overflow. No NaN/Inf reaches the ADC.
        if ((g != 1.0 || !seq_.lights.empty() || !seq_.spots.empty()) && !cv::checkRange(fs.photocurrent_a))
            throw config::ConfigError(fmt::format(
                "frame {}: sequence.illumination / lights / spots give a non-finite photocurrent (lower the gains)",
                index));
        const double period = seq_.frame_period_s > 0.0 ? seq_.frame_period_s : t_max_s;
        fs.gain = flicker_segments(seq_.flicker, seq_.flicker.t_offset_s + index * period, t_max_s);
        return fs;
    }

private:
    std::vector<cv::Mat_<double>> planes_;
    SequenceSpec seq_;
    int w_, h_;
    std::string desc_;
};

}  // namespace

std::unique_ptr<StimulusSource> make_sequence_source(std::vector<cv::Mat_<double>> planes_a, const SequenceSpec& seq,
                                                     int width, int height, std::string description)
{
    return std::make_unique<SequenceSource>(std::move(planes_a), seq, width, height, std::move(description));
}

}  // namespace sehdr::stimuli

#include "energy/energy_model.hpp"

#include <algorithm>
#include <stdexcept>

namespace sehdr::energy {

std::int64_t switch_count(int w, int h)
{
    return std::int64_t(std::max(w - 1, 0)) * h + std::int64_t(w) * std::max(h - 1, 0);
}

Breakdown frame_energy(const FrameActivity& a, const Coefficients& c)
{
    Breakdown b;
    const double v2 = c.vdd_v * c.vdd_v;
    // A gate line charged and discharged once draws C·Vdd² from the supply.
    b.gl_en_gate_j = double(a.pulses) * double(switch_count(a.width, a.height)) * c.switch_gate_c_f * v2;
    b.charge_sharing_j = a.sharing_loss_j;
    // Each output transition pair draws C·Vdd²: C·Vdd²/2 per transition.
    b.buffers_j = 0.5 * double(a.buffer_toggles) * c.buffer_load_c_f * v2;
    // Restoring Q = C·ΔV at the Vrst supply draws Vrst·Q (half of it is lost
    // in the reset switch, half stored again).
    b.reset_j = a.v_reset_v * a.reset_charge_c;
    b.adc_j = double(a.conversions) * c.adc_fom_j * double(std::int64_t(1) << a.adc_bits);
    b.readout_j = 8.0 * double(a.readout_bytes) * c.readout_j_per_bit;
    b.host_link_j = 8.0 * double(a.host_bytes) * c.host_link_j_per_bit;
    return b;
}

double sharing_loss_from_sums_j(double sum_wv2, double sum_wv, double sum_w, double c_unit_f)
{
    if (!(sum_w > 0)) return 0.0;
    // Σ w (v − V̄)² = Σ w v² − (Σ w v)²/Σ w; rounding may leave a tiny negative.
    return 0.5 * c_unit_f * std::max(0.0, sum_wv2 - sum_wv * sum_wv / sum_w);
}

double sharing_loss_j(const cv::Mat_<double>& va_v, double c_f, const cv::Mat_<double>& c_plane_f)
{
    if (!c_plane_f.empty() && c_plane_f.size() != va_v.size())
        throw std::invalid_argument("sharing_loss_j: plane sizes differ");
    double sw = 0, swv = 0;
    for (int y = 0; y < va_v.rows; ++y)
        for (int x = 0; x < va_v.cols; ++x) {
            const double w = c_plane_f.empty() ? c_f : c_plane_f(y, x);
            sw += w;
            swv += w * va_v(y, x);
        }
    const double mean = swv / sw;
    double e = 0;
    for (int y = 0; y < va_v.rows; ++y)
        for (int x = 0; x < va_v.cols; ++x) {
            const double w = c_plane_f.empty() ? c_f : c_plane_f(y, x), d = va_v(y, x) - mean;
            e += 0.5 * w * d * d;
        }
    return e;
}

double stored_energy_j(const cv::Mat_<double>& va, double c_f) { return 0.5 * c_f * va.dot(va); }

double rc_dissipation_j(const cv::Mat_<double>& va0, const cv::Mat_<double>& va1, double c_f,
                        const cv::Mat_<double>& slew, double gain, double dt_s)
{
    if (va0.size() != va1.size() || (!slew.empty() && slew.size() != va0.size()))
        throw std::invalid_argument("rc_dissipation_j: plane sizes differ");
    double e = stored_energy_j(va0, c_f) - stored_energy_j(va1, c_f);
    if (!slew.empty() && dt_s > 0) {
        // Power into node i's sink: I_i·V_i with I_i = C·g·a_i.
        double w = 0;
        for (int y = 0; y < va0.rows; ++y)
            for (int x = 0; x < va0.cols; ++x) w += slew(y, x) * 0.5 * (va0(y, x) + va1(y, x));
        e -= c_f * gain * dt_s * w;
    }
    return std::max(e, 0.0);
}

}  // namespace sehdr::energy

#include "pixel/pixel_area.hpp"

#include <stdexcept>

namespace sehdr::pixel {

AreaEstimate estimate_area(const AreaInputs& in)
{
    if (!(in.pitch_m > 0) || !(in.fill_factor > 0) || !(in.m > 0) || !(in.buffer_m2 >= 0) || !(in.switch_m2 >= 0) ||
        in.va_share < 1)
        throw std::invalid_argument("estimate_area: pitch, fill factor and m must be > 0, areas >= 0, k >= 1");
    AreaEstimate a{};
    a.pixel_m2 = in.pitch_m * in.pitch_m;
    a.large_pd_m2 = in.fill_factor * a.pixel_m2;
    a.small_pd_m2 = a.large_pd_m2 / in.m;
    a.per_node_m2 = a.small_pd_m2 + in.buffer_m2 + 2.0 * in.switch_m2;
    if (a.large_pd_m2 + a.per_node_m2 > a.pixel_m2)
        throw std::invalid_argument("estimate_area: the paper's pixel does not fit its pitch (large + small photodiode "
                                    "+ buffer + switches exceed pitch^2): check pixel.fill_factor, pixel.m, "
                                    "pixel.area.buffer and pixel.area.switch");
    const double k2 = double(in.va_share) * double(in.va_share);
    a.freed_per_pixel_m2 = a.per_node_m2 * (1.0 - 1.0 / k2);
    a.fill_factor_unshared = in.fill_factor;
    a.fill_factor_shared = (a.large_pd_m2 + a.freed_per_pixel_m2) / a.pixel_m2;
    return a;
}

}  // namespace sehdr::pixel

#include "kernels/adc.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace sehdr::kernels {

int convert_one(double v, const AdcParams& adc)
{
    const double c = std::floor((adc.v_dark_v - v) / adc.lsb_v() + 0.5);
    return static_cast<int>(std::clamp(c, 0.0, double(adc.top_code())));
}

namespace {

// One row: the same arithmetic as convert_one, in loops the compiler
// vectorises (built for AVX2 and the baseline; no contraction, same codes).
template <class Code>
__attribute__((target_clones("avx2", "default"))) void convert_row(const double* in, Code* out, int n, double v_dark,
                                                                   double lsb, double top)
{
    for (int x = 0; x < n; ++x) {
        const double c = std::floor((v_dark - in[x]) / lsb + 0.5);
        out[x] = Code(std::min(std::max(c, 0.0), top));
    }
}

}  // namespace

void convert(const cv::Mat_<double>& vpx_v, const AdcParams& adc, cv::Mat& codes)
{
    const int type = adc.bits <= 8 ? CV_8UC1 : CV_16UC1;
    codes.create(vpx_v.rows, vpx_v.cols, type);
    // Column-parallel in the chip; row blocks on the host's cores here.
    tbb::parallel_for(tbb::blocked_range<int>(0, vpx_v.rows, 16), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            const double* in = vpx_v[y];
            const double lsb = adc.lsb_v(), top = double(adc.top_code());
            if (type == CV_8UC1)
                convert_row(in, codes.ptr<std::uint8_t>(y), vpx_v.cols, adc.v_dark_v, lsb, top);
            else
                convert_row(in, codes.ptr<std::uint16_t>(y), vpx_v.cols, adc.v_dark_v, lsb, top);
        }
    });
}

}  // namespace sehdr::kernels

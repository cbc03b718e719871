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

// One row: the same arithmetic as convert_one, in a loop the compiler
// vectorises.  Inlined into one plain function per instruction set and code
// width (below): function templates cannot carry target_clones under clang, so
// the dispatch is explicit and the same under both compilers.  No contraction
// (-ffp-contract=off) and only correctly rounded operations (divide, add,
// floor, min/max): every instruction set gives the same codes.
template <class Code>
[[gnu::always_inline]] inline void row_body(const double* in, Code* out, int n, double v_dark, double lsb, double top)
{
    for (int x = 0; x < n; ++x) {
        const double c = std::floor((v_dark - in[x]) / lsb + 0.5);
        out[x] = Code(std::min(std::max(c, 0.0), top));
    }
}

void row_u8_baseline(const double* in, std::uint8_t* out, int n, double v_dark, double lsb, double top)
{
    row_body(in, out, n, v_dark, lsb, top);
}

void row_u16_baseline(const double* in, std::uint16_t* out, int n, double v_dark, double lsb, double top)
{
    row_body(in, out, n, v_dark, lsb, top);
}

#if defined(__x86_64__) || defined(__i386__)
#define SEHDR_ADC_HAS_AVX2 1
__attribute__((target("avx2"))) void row_u8_avx2(const double* in, std::uint8_t* out, int n, double v_dark, double lsb,
                                                 double top)
{
    row_body(in, out, n, v_dark, lsb, top);
}

__attribute__((target("avx2"))) void row_u16_avx2(const double* in, std::uint16_t* out, int n, double v_dark,
                                                  double lsb, double top)
{
    row_body(in, out, n, v_dark, lsb, top);
}
#else
#define SEHDR_ADC_HAS_AVX2 0
#endif

template <class Code>
void row(const double* in, Code* out, int n, const AdcParams& adc, AdcIsa isa)
{
    const double v_dark = adc.v_dark_v, lsb = adc.lsb_v(), top = double(adc.top_code());
#if SEHDR_ADC_HAS_AVX2
    if (isa == AdcIsa::avx2) {
        if constexpr (sizeof(Code) == 1)
            row_u8_avx2(in, out, n, v_dark, lsb, top);
        else
            row_u16_avx2(in, out, n, v_dark, lsb, top);
        return;
    }
#endif
    if constexpr (sizeof(Code) == 1)
        row_u8_baseline(in, out, n, v_dark, lsb, top);
    else
        row_u16_baseline(in, out, n, v_dark, lsb, top);
}

}  // namespace

bool adc_isa_available(AdcIsa isa)
{
    if (isa == AdcIsa::baseline) return true;
#if SEHDR_ADC_HAS_AVX2
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

AdcIsa adc_isa_selected()
{
    static const AdcIsa selected = adc_isa_available(AdcIsa::avx2) ? AdcIsa::avx2 : AdcIsa::baseline;
    return selected;
}

void convert_row(const double* vpx_v, std::uint8_t* codes, int n, const AdcParams& adc, AdcIsa isa)
{
    if (!adc_isa_available(isa)) isa = AdcIsa::baseline;
    row(vpx_v, codes, n, adc, isa);
}

void convert_row(const double* vpx_v, std::uint16_t* codes, int n, const AdcParams& adc, AdcIsa isa)
{
    if (!adc_isa_available(isa)) isa = AdcIsa::baseline;
    row(vpx_v, codes, n, adc, isa);
}

void convert(const cv::Mat_<double>& vpx_v, const AdcParams& adc, cv::Mat& codes)
{
    const int type = adc.bits <= 8 ? CV_8UC1 : CV_16UC1;
    codes.create(vpx_v.rows, vpx_v.cols, type);
    const AdcIsa isa = adc_isa_selected();
    // Column-parallel in the chip; row blocks on the host's cores here.
    tbb::parallel_for(tbb::blocked_range<int>(0, vpx_v.rows, 16), [&](const tbb::blocked_range<int>& r) {
        for (int y = r.begin(); y != r.end(); ++y) {
            if (type == CV_8UC1)
                row(vpx_v[y], codes.ptr<std::uint8_t>(y), vpx_v.cols, adc, isa);
            else
                row(vpx_v[y], codes.ptr<std::uint16_t>(y), vpx_v.cols, adc, isa);
        }
    });
}

}  // namespace sehdr::kernels

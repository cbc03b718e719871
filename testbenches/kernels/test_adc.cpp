#include "kernels/adc.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

using namespace sehdr::kernels;

TEST_CASE("ADC: mid-tread transfer, clamping and the saturated top code", "[kernels][adc]")
{
    AdcParams a;  // 8 bit, 1.5 V -> 0, 0 V -> 255
    const double lsb = a.lsb_v();
    CHECK(lsb == Approx(1.5 / 255));
    CHECK(convert_one(1.5, a) == 0);
    CHECK(convert_one(1.6, a) == 0);  // above v_dark clamps at 0
    CHECK(convert_one(1.5 - 0.49 * lsb, a) == 0);
    CHECK(convert_one(1.5 - 0.51 * lsb, a) == 1);
    CHECK(convert_one(0.0, a) == 255);
    CHECK(convert_one(-1.0, a) == 255);  // beyond v_sat: saturated
    CHECK(convert_one(0.51 * lsb, a) == 254);
    a.bits = 10;
    cv::Mat_<double> v(1, 3);
    v << 1.5, 0.7, 0.0;
    cv::Mat codes;
    convert(v, a, codes);
    REQUIRE(codes.type() == CV_16UC1);
    CHECK(codes.at<std::uint16_t>(0, 0) == 0);
    CHECK(codes.at<std::uint16_t>(0, 1) == 546);  // round(0.8 V / LSB = 545.6)
    CHECK(codes.at<std::uint16_t>(0, 2) == 1023);
}

// Every instruction set's row converter gives the codes of convert_one, bit for
// bit: random voltages over and beyond the range, the half-LSB decision points
// and their neighbours one ulp away, rows whose length leaves a vector tail.
TEST_CASE("ADC: the row converter of every instruction set gives the same codes", "[kernels][adc]")
{
    std::mt19937_64 rng(1288);
    for (const int bits : {8, 10, 12, 16}) {
        AdcParams a;
        a.bits = bits;
        a.v_dark_v = 1.43;
        a.v_sat_v = 0.27;
        const double lsb = a.lsb_v();
        std::vector<double> v;
        v.reserve(4000);
        std::uniform_real_distribution<double> u(a.v_sat_v - 0.2, a.v_dark_v + 0.2);
        for (int i = 0; i < 4000; ++i) v.push_back(u(rng));
        std::uniform_int_distribution<int> code(0, a.top_code());
        for (int i = 0; i < 1000; ++i) {
            const double edge = a.v_dark_v - (code(rng) + 0.5) * lsb;
            v.push_back(edge);
            v.push_back(std::nextafter(edge, 0.0));
            v.push_back(std::nextafter(edge, 10.0));
        }
        v.push_back(a.v_dark_v);
        v.push_back(a.v_sat_v);
        v.push_back(-1e300);
        v.push_back(1e300);
        v.push_back(std::nextafter(a.v_sat_v - 0.5 * lsb, 10.0));
        const int n = int(v.size());
        REQUIRE(n % 8 == 5);  // a vector tail behind any width up to 8
        std::vector<std::uint16_t> ref(n), base(n), avx2(n);
        for (int i = 0; i < n; ++i) ref[i] = std::uint16_t(convert_one(v[i], a));
        if (bits <= 8) {
            std::vector<std::uint8_t> b8(n), a8(n);
            convert_row(v.data(), b8.data(), n, a, AdcIsa::baseline);
            convert_row(v.data(), a8.data(), n, a, AdcIsa::avx2);
            std::copy(b8.begin(), b8.end(), base.begin());
            std::copy(a8.begin(), a8.end(), avx2.begin());
        } else {
            convert_row(v.data(), base.data(), n, a, AdcIsa::baseline);
            convert_row(v.data(), avx2.data(), n, a, AdcIsa::avx2);
        }
        // The codes span the whole range, both clamps included.
        CHECK(*std::min_element(ref.begin(), ref.end()) == 0);
        CHECK(*std::max_element(ref.begin(), ref.end()) == a.top_code());
        INFO("bits " << bits << ", AVX2 on this CPU: " << adc_isa_available(AdcIsa::avx2));
        CHECK(base == ref);
        CHECK(avx2 == ref);
        // The whole-frame converter (the dispatched one) agrees as well.
        cv::Mat_<double> m(1, n, v.data());
        cv::Mat codes;
        convert(m, a, codes);
        std::vector<std::uint16_t> frame(n);
        for (int i = 0; i < n; ++i) frame[i] = bits <= 8 ? codes.at<std::uint8_t>(0, i) : codes.at<std::uint16_t>(0, i);
        CHECK(frame == ref);
    }
}

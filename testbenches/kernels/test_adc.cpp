#include "kernels/adc.hpp"

#include <catch2/catch.hpp>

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

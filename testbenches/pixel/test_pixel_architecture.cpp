// Node maps of the pixel architectures and the area estimate.
#include "pixel/architecture_factory.hpp"
#include "pixel/pixel_area.hpp"
#include "pixel/shared_va_pixel.hpp"

#include <catch2/catch.hpp>

using namespace sehdr;

TEST_CASE("paper pixel: node grid = pixel grid, planes shared, not copied", "[pixel]")
{
    const auto a = pixel::make_architecture(1, 7, 5);
    CHECK(a->name() == "paper");
    CHECK(a->identity());
    CHECK(a->node_width() == 7);
    CHECK(a->node_height() == 5);
    cv::Mat_<double> p(5, 7, 1.5);
    CHECK(a->node_current(p).data == p.data);
    CHECK(a->to_pixels(p).data == p.data);
}

TEST_CASE("shared Va: partial blocks at the right and bottom edges hold the pixels left", "[pixel]")
{
    // 7 x 5 pixels, k = 3: nodes 3 x 2; the last column of nodes holds 1 column,
    // the last row of nodes 2 rows.
    const pixel::SharedVaPixel a(7, 5, 3);
    CHECK(a.node_width() == 3);
    CHECK(a.node_height() == 2);
    CHECK(a.pixels_of_node(0, 0) == 9);
    CHECK(a.pixels_of_node(2, 0) == 3);
    CHECK(a.pixels_of_node(0, 1) == 6);
    CHECK(a.pixels_of_node(2, 1) == 2);
    cv::Mat_<double> p(5, 7);
    for (int y = 0; y < 5; ++y)
        for (int x = 0; x < 7; ++x) p(y, x) = 1 + x + 10 * y;
    const auto n = a.node_current(p);
    // Block means: node (0,0) = mean over x 0..2, y 0..2 = 1 + 1 + 10 = 12.
    CHECK(n(0, 0) == Approx(12.0));
    CHECK(n(0, 2) == Approx(1 + 6 + 10));  // x = 6, y 0..2
    CHECK(n(1, 0) == Approx(1 + 1 + 35));  // x 0..2, y 3..4
    CHECK(n(1, 2) == Approx(1 + 6 + 35));  // x = 6, y 3..4
    // Charge view: the sum over nodes of mean x pixels equals the sum over pixels.
    double s_nodes = 0;
    for (int ny = 0; ny < 2; ++ny)
        for (int nx = 0; nx < 3; ++nx) s_nodes += n(ny, nx) * a.pixels_of_node(nx, ny);
    CHECK(s_nodes == Approx(cv::sum(p)[0]).epsilon(1e-14));
    const auto back = a.to_pixels(n);
    CHECK(back(4, 6) == n(1, 2));
    CHECK(back(2, 3) == n(0, 1));
    CHECK(a.node_x(6) == 2);
    CHECK(a.node_y(4) == 1);
}

TEST_CASE("area: sharing gives the small photodiode, buffer and switches back to the large photodiodes",
          "[pixel][area]")
{
    pixel::AreaInputs in;  // prototype estimates: 19.6 um pitch, FF 0.25, m = 1
    in.va_share = 1;
    const auto a1 = pixel::estimate_area(in);
    CHECK(a1.fill_factor_shared == a1.fill_factor_unshared);
    CHECK(a1.freed_per_pixel_m2 == 0.0);
    in.va_share = 2;
    const auto a2 = pixel::estimate_area(in);
    // per node: 96.04 um^2 small photodiode + 20 buffer + 2 x 2 switches = 120.04 um^2; 3/4 of it freed.
    CHECK(a2.per_node_m2 == Approx(120.04e-12).epsilon(1e-9));
    CHECK(a2.freed_per_pixel_m2 == Approx(0.75 * 120.04e-12).epsilon(1e-9));
    CHECK(a2.fill_factor_shared == Approx(0.25 + 0.75 * 120.04e-12 / (19.6e-6 * 19.6e-6)).epsilon(1e-9));
    in.va_share = 4;
    const auto a4 = pixel::estimate_area(in);
    CHECK(a4.fill_factor_shared > a2.fill_factor_shared);
    // Never more than the whole node back: k -> inf gives per_node.
    CHECK(a4.fill_factor_shared < 0.25 + a4.per_node_m2 / a4.pixel_m2);
    in.fill_factor = 0.6;  // 0.6 + 0.6 (m = 1) > 1: does not fit
    CHECK_THROWS_AS(pixel::estimate_area(in), std::invalid_argument);
}

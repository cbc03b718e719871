#include "pixel/shared_va_pixel.hpp"

#include <algorithm>
#include <stdexcept>

namespace sehdr::pixel {

SharedVaPixel::SharedVaPixel(int width, int height, int k)
    : PixelArchitecture(width, height), k_(k), nw_((width + k - 1) / k), nh_((height + k - 1) / k)
{
    if (k < 1 || width < 1 || height < 1)
        throw std::invalid_argument("SharedVaPixel: k, width and height must be >= 1");
}

int SharedVaPixel::pixels_of_node(int nx, int ny) const
{
    const int bw = std::min(k_, w_ - nx * k_), bh = std::min(k_, h_ - ny * k_);
    return bw * bh;
}

cv::Mat_<double> SharedVaPixel::node_current(const cv::Mat_<double>& px) const
{
    if (px.rows != h_ || px.cols != w_) throw std::invalid_argument("SharedVaPixel::node_current: plane size");
    if (k_ == 1) return px;
    cv::Mat_<double> sum(nh_, nw_, 0.0);
    for (int y = 0; y < h_; ++y) {
        const double* row = px[y];
        double* out = sum[y / k_];
        for (int x = 0; x < w_; ++x) out[x / k_] += row[x];
    }
    for (int ny = 0; ny < nh_; ++ny)
        for (int nx = 0; nx < nw_; ++nx) sum(ny, nx) /= double(pixels_of_node(nx, ny));
    return sum;
}

cv::Mat_<double> SharedVaPixel::to_pixels(const cv::Mat_<double>& node) const
{
    if (node.rows != nh_ || node.cols != nw_) throw std::invalid_argument("SharedVaPixel::to_pixels: plane size");
    if (k_ == 1) return node;
    cv::Mat_<double> px(h_, w_);
    for (int y = 0; y < h_; ++y) {
        const double* in = node[y / k_];
        double* out = px[y];
        for (int x = 0; x < w_; ++x) out[x] = in[x / k_];
    }
    return px;
}

}  // namespace sehdr::pixel

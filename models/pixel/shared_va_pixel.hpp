// The shared-Va pixel (docs/models/pixel_architectures.md): one small
// photodiode, Va node and buffer per k x k block of large photodiodes, the
// paper's future work.  Blocks at the right and bottom edges are partial
// (they hold the pixels that are left).  The block's small photodiode current
// is the mean large-photodiode current of the block divided by m (the array
// divides by m); the block's buffer gates every large photodiode of the block.
#pragma once

#include "pixel/pixel_architecture.hpp"

#include <opencv2/core.hpp>

#include <string>

namespace sehdr::pixel {

class SharedVaPixel final : public PixelArchitecture {
public:
    SharedVaPixel(int width, int height, int k);
    std::string name() const override { return "shared_va"; }
    int block() const { return k_; }
    int node_width() const override { return nw_; }
    int node_height() const override { return nh_; }
    bool identity() const override { return k_ == 1; }
    int node_x(int x) const override { return x / k_; }
    int node_y(int y) const override { return y / k_; }
    int pixels_of_node(int nx, int ny) const override;
    // Block mean (sum over the block's pixels in raster order, / their count).
    cv::Mat_<double> node_current(const cv::Mat_<double>& px) const override;
    cv::Mat_<double> to_pixels(const cv::Mat_<double>& node) const override;

private:
    int k_, nw_, nh_;
};

}  // namespace sehdr::pixel

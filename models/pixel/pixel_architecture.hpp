// PixelArchitecture: how the large photodiodes of the pixel grid map onto the
// Va nodes the array advances (docs/models/pixel_architectures.md).
//
// The array state lives on two grids: the large photodiodes (their current
// and Vpx) on the PIXEL grid, the Va nodes with their buffers, thresholds,
// capacitances and gain-weighted on-time q on the NODE grid.  An architecture
// says
//  - which node each large photodiode belongs to (node_x, node_y): that node's
//    buffer gates it, so Vpx = Vrst - I_px * q_node / C_px;
//  - how a node is driven: its small photodiode's current, expressed in
//    large-photodiode amperes (node_current; the array divides by m);
//  - how nodes are connected: GL_EN joins every node to its 4 neighbours on
//    the node grid (reflecting borders), which is what the switch models
//    solve on.
// The plane pass runs over nodes only; for the paper's pixel (1x1) the node
// grid is the pixel grid and every mapping is the identity (planes shared,
// not copied), so nothing costs more than before.  Plain C++.
#pragma once

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace sehdr::pixel {

class PixelArchitecture {
public:
    PixelArchitecture(int width, int height) : w_(width), h_(height) {}
    virtual ~PixelArchitecture() = default;

    virtual std::string name() const = 0;
    int pixel_width() const { return w_; }
    int pixel_height() const { return h_; }
    virtual int node_width() const = 0;
    virtual int node_height() const = 0;
    // True when node grid == pixel grid with the identity map.
    virtual bool identity() const = 0;
    // Node of the large photodiode at column x / row y.
    virtual int node_x(int x) const = 0;
    virtual int node_y(int y) const = 0;
    // Large photodiodes per node (1 for the paper's pixel).
    virtual int pixels_of_node(int nx, int ny) const = 0;

    // Drive of every node from a pixel-grid plane (A): the current of its
    // small photodiode times m.  May share `px`'s data (identity).
    virtual cv::Mat_<double> node_current(const cv::Mat_<double>& px) const = 0;
    // A node plane seen from the pixel grid: each pixel takes its node's
    // value.  May share `node`'s data (identity).
    virtual cv::Mat_<double> to_pixels(const cv::Mat_<double>& node) const = 0;

protected:
    int w_, h_;
};

// The paper's pixel: one small photodiode, Va node and buffer per pixel.
class PaperPixel final : public PixelArchitecture {
public:
    using PixelArchitecture::PixelArchitecture;
    std::string name() const override { return "paper"; }
    int node_width() const override { return w_; }
    int node_height() const override { return h_; }
    bool identity() const override { return true; }
    int node_x(int x) const override { return x; }
    int node_y(int y) const override { return y; }
    int pixels_of_node(int, int) const override { return 1; }
    cv::Mat_<double> node_current(const cv::Mat_<double>& px) const override { return px; }
    cv::Mat_<double> to_pixels(const cv::Mat_<double>& node) const override { return node; }
};

}  // namespace sehdr::pixel

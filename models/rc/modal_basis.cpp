#include "rc/modal_basis.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace sehdr::rc {

namespace {

std::vector<double> eigen_1d(int n_grid, int n_modes)
{
    // 4 sin²(πk/2N): the 1-D reflecting Laplacian (DCT-II) and, for the same
    // k, the 2N-periodic ring of its mirror extension.
    std::vector<double> l(n_modes);
    const double pi = 3.141592653589793238462643;
    for (int k = 0; k < n_modes; ++k) {
        const double s = std::sin(pi * k / (2.0 * n_grid));
        l[k] = 4.0 * s * s;
    }
    return l;
}

}  // namespace

ModalBasis::ModalBasis(int width, int height) : w_(width), h_(height)
{
    if (width < 1 || height < 1)
        throw std::invalid_argument("ModalBasis: grid size must be at least 1x1, got " + std::to_string(width) + "x" +
                                    std::to_string(height));
    // A 1-wide dimension has the single mode 0 and needs no extension; a
    // 1×1 grid goes through the DFT because cv::dct refuses it.
    mirrored_ = (w_ % 2 != 0 && w_ > 1) || (h_ % 2 != 0 && h_ > 1) || (w_ == 1 && h_ == 1);
    if (!mirrored_) {
        sw_ = w_;
        sh_ = h_;
        lx_ = eigen_1d(w_, w_);
        ly_ = eigen_1d(h_, h_);
        col_mode_.resize(sw_);
        row_reg_.resize(sh_);
        for (int j = 0; j < sw_; ++j) col_mode_[j] = j;
        for (int i = 0; i < sh_; ++i) row_reg_[i] = i;
        row_packed_ = row_reg_;
        jb_ = 0;
        je_ = sw_;
        mode0_scale_ = std::sqrt(static_cast<double>(w_) * h_);
    } else {
        sw_ = 2 * w_;
        sh_ = 2 * h_;
        // Ring modes k = 0..N (k and 2N-k share the eigenvalue).
        lx_ = eigen_1d(w_, w_ + 1);
        ly_ = eigen_1d(h_, h_ + 1);
        // CCS layout of a real 2-D DFT with even sizes (OpenCV): columns 0 and
        // sw-1 hold Re/Im pairs of the kx = 0 and kx = N column transforms,
        // packed along the rows (row 0: k=0, rows 2r-1, 2r: k=r, last row:
        // k=N); the other columns are Re/Im pairs of kx = (j+1)/2 with full
        // complex rows ky = i (negative frequencies share |ky|).
        col_mode_.resize(sw_);
        col_mode_[0] = 0;
        for (int j = 1; j < sw_ - 1; ++j) col_mode_[j] = (j + 1) / 2;
        col_mode_[sw_ - 1] = w_;
        row_reg_.resize(sh_);
        row_packed_.resize(sh_);
        for (int i = 0; i < sh_; ++i) {
            row_reg_[i] = std::min(i, sh_ - i);
            row_packed_[i] = (i + 1) / 2;
        }
        jb_ = 1;
        je_ = sw_ - 1;
        packed_cols_ = {0, sw_ - 1};
        mode0_scale_ = 4.0 * static_cast<double>(w_) * h_;
        ext_.create(sh_, sw_);
    }
    lmin_ = 0.0;
    if (w_ > 1) lmin_ = lx_[1];
    if (h_ > 1) lmin_ = (lmin_ > 0.0) ? std::min(lmin_, ly_[1]) : ly_[1];
}

void ModalBasis::forward(const cv::Mat_<double>& field, cv::Mat_<double>& spec)
{
    if (field.rows != h_ || field.cols != w_)
        throw std::invalid_argument("ModalBasis::forward: plane is " + std::to_string(field.cols) + "x" +
                                    std::to_string(field.rows) + ", expected " + std::to_string(w_) + "x" +
                                    std::to_string(h_));
    if (!mirrored_) {
        cv::dct(field, spec);
        return;
    }
    // Half-sample symmetric extension: [f, fliplr f; flipud f, flip both f].
    field.copyTo(ext_(cv::Rect(0, 0, w_, h_)));
    cv::flip(field, ext_(cv::Rect(w_, 0, w_, h_)), 1);
    cv::flip(ext_(cv::Rect(0, 0, sw_, h_)), ext_(cv::Rect(0, h_, sw_, h_)), 0);
    if (spec.rows != sh_ || spec.cols != sw_) spec.create(sh_, sw_);
    cv::dft(ext_, spec, 0);
}

void ModalBasis::inverse(const cv::Mat_<double>& spec, cv::Mat_<double>& field)
{
    if (!mirrored_) {
        cv::dct(spec, field, cv::DCT_INVERSE);
        return;
    }
    cv::dft(spec, ext_, cv::DFT_INVERSE | cv::DFT_REAL_OUTPUT | cv::DFT_SCALE);
    if (field.rows != h_ || field.cols != w_) field.create(h_, w_);
    ext_(cv::Rect(0, 0, w_, h_)).copyTo(field);
}

}  // namespace sehdr::rc

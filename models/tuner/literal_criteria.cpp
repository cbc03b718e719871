#include "tuner/literal_criteria.hpp"

#include "tuner/hist_correlation.hpp"
#include "tuner/histogram_math.hpp"

namespace sehdr::tuner {

double LiteralFlatCorrelation::evaluate(const cv::Mat& hist) const
{
    const HistView v = hist_view(hist);
    flat_.create(hist.rows, hist.cols, CV_32F);
    flat_.setTo(cv::Scalar(v.total / v.bins));
    return correl_like_opencv(v.h, flat_.ptr<float>(), v.bins);
}

double LiteralEqualizeHistCorrelation::evaluate(const cv::Mat& hist) const
{
    const HistView v = hist_view(hist);
    equalized_.create(hist.rows, hist.cols, CV_32F);
    equalized_histogram(v.h, v.bins, equalized_.ptr<float>());
    return correl_like_opencv(v.h, equalized_.ptr<float>(), v.bins);
}

}  // namespace sehdr::tuner

// Histogram quality criteria: the `corr` figure of the paper's flowchart.
//
// Every criterion maps a histogram to one number where larger is better (the
// flowchart improves while corr rises and restarts when it falls below
// k2·prev_corr).  Formulas and the reason the literal readings are degenerate:
// docs/models/tuner.md.
#pragma once

#include "tuner/tuner_variants.hpp"

#include <opencv2/core.hpp>

#include <memory>
#include <string>

namespace sehdr::tuner {

class Criterion {
public:
    virtual ~Criterion() = default;
    // The key value of tuner.criterion that selects this criterion.
    virtual std::string name() const = 0;
    // hist: 1×B or B×1, CV_32FC1, continuous (as cv::calcHist writes it), counts
    // >= 0, B >= 2, total > 0 (otherwise std::invalid_argument).
    // Not thread-safe on one instance: criteria that correlate with a reference histogram keep
    // their scratch arrays as members so that no frame allocates.
    virtual double evaluate(const cv::Mat& hist) const = 0;
};

// name: corr | emd | ks | flat | equalize_hist.  Anything else throws
// config::ConfigError naming tuner.criterion.
std::unique_ptr<Criterion> make_criterion(CriterionKind kind);
// By name (the table of tuner_variants.hpp), for tests and tools.
std::unique_ptr<Criterion> make_criterion(const std::string& name);

}  // namespace sehdr::tuner

// Collecting a sweep: DIR/sweep.csv from every point's own outputs, then the
// plots and the index page.
//
// Metrics are taken generically, so that a metric the run learns to compute
// appears in sweep.csv without a change here: every numeric column of the last
// row of the point's frames.csv (`corr` -> `corr_last`, `t_adj_s` ->
// `t_adj_last_s`: the unit suffix stays last), `frames_to_lock`, and every
// number under "metrics" in its summary.json.  The contract columns come first.
#pragma once

#include <algorithm>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace sehdr::app {

using MetricRow = std::vector<std::pair<std::string, std::string>>;  // name, value text as written

// The metrics of one finished run (its --out directory).
MetricRow point_metrics(const std::filesystem::path& run_out);

// `corr` -> `corr_last`, `t_adj_s` -> `t_adj_last_s`.
std::string last_metric_name(const std::string& column);

struct GatherCounts {
    int ok = 0, failed = 0, unfinished = 0;
};

// Reads DIR/sweep.json and DIR/points/*, writes DIR/sweep.csv (atomically);
// with `plots`, renders DIR/plots/ and DIR/index.md (a warning if that fails).
GatherCounts gather_sweep(const std::filesystem::path& dir, bool plots);

}  // namespace sehdr::app

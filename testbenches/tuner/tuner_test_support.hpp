// Helpers for the tuner tests: histograms from lists, scripted metric scenes
// and a tiny model of the FPGA register latch for loop-timing tests.
#pragma once

#include "tuner/policy.hpp"

#include <catch2/catch.hpp>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <utility>
#include <vector>

namespace sehdr::tuner::test {

inline cv::Mat hist_row(std::initializer_list<float> v)
{
    cv::Mat h(1, static_cast<int>(v.size()), CV_32F);
    int i = 0;
    for (float x : v) h.at<float>(0, i++) = x;
    return h;
}

inline cv::Mat hist_one_bin(int bins, int bin, float count)
{
    cv::Mat h = cv::Mat::zeros(bins, 1, CV_32F);
    h.at<float>(bin) = count;
    return h;
}

// Metrics a frame captured with T_adj would give: the scripted "scene".
using Scene = std::function<std::pair<std::int64_t, double>(double t_adj_s)>;

// sat falls and corr rises step by step up to step `best`, then both worsen:
// the flowchart must lock at best·ΔT_adj.
inline Scene peaked_scene(double dt_s, int best)
{
    return [dt_s, best](double t) {
        const int k = static_cast<int>(std::lround(t / dt_s));
        if (k <= best) return std::pair<std::int64_t, double>{5000 - 600 * k, 0.90 + 0.01 * k};
        return std::pair<std::int64_t, double>{5000 - 600 * best + 300 * (k - best),
                                               0.90 + 0.01 * best - 0.02 * (k - best)};
    };
}

struct LoopRecord {
    std::vector<Observation> observations;
    std::vector<Decision> decisions;
};

// Closed loop with the FPGA's shadow-register latch: the value written after
// frame n is applied from frame n + 1 + delay_frames on (delay 0 = the write
// lands before the next frame starts).  `repeat` lists frame numbers the FPGA
// delivers twice (same capture, same T_adj).
inline LoopRecord run_loop(Policy& policy, const Scene& scene, int frames, int delay_frames, double initial_t_adj_s,
                           const std::vector<int>& repeat = {})
{
    LoopRecord r;
    std::map<int, double> writes;  // frame index -> value latched at its start
    double latched = initial_t_adj_s;
    writes[0] = policy.initial_command_s();  // written at start-up, before frame 0
    if (delay_frames > 0) writes.erase(0), writes[delay_frames] = policy.initial_command_s();
    for (int n = 0; n < frames; ++n) {
        if (auto it = writes.find(n); it != writes.end()) latched = it->second;
        const auto [sat, corr] = scene(latched);
        const Observation o{n, latched, sat, corr};
        const int times = 1 + static_cast<int>(std::count(repeat.begin(), repeat.end(), n));
        for (int i = 0; i < times; ++i) {
            r.observations.push_back(o);
            r.decisions.push_back(policy.observe(o));
        }
        writes[n + 1 + delay_frames] = r.decisions.back().next_t_adj_s;
    }
    return r;
}

// A replayed decision equals the live one in every field.
inline void check_same_decision(const Decision& replayed, const Decision& live)
{
    CHECK(replayed.next_t_adj_s == live.next_t_adj_s);
    CHECK(replayed.phase == live.phase);
    CHECK(replayed.event == live.event);
    CHECK(replayed.t_prev_s == live.t_prev_s);
    CHECK(replayed.prev_sat == live.prev_sat);
    CHECK(replayed.prev_corr == live.prev_corr);
}

}  // namespace sehdr::tuner::test

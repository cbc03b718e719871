// Runs the SystemC system on a given photocurrent plane and keeps what the
// tests compare: the analog planes of each frame, the tuner log, the VCD.
#pragma once

#include "app/full_config.hpp"
#include "kernels/closed_form.hpp"
#include "sc/host_tuner.hpp"
#include "stimuli/stimulus.hpp"
#include "test_planes.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace sehdr::testing {

// A still scene: the same plane every frame, constant illumination.
class PlaneSource : public stimuli::StimulusSource {
public:
    explicit PlaneSource(cv::Mat_<double> plane, std::vector<stimuli::GainSegment> gain = {{0.0, 1.0}})
        : plane_(std::move(plane)), gain_(std::move(gain))
    {}
    int width() const override { return plane_.cols; }
    int height() const override { return plane_.rows; }
    stimuli::FrameStimulus frame(int, double) const override { return {plane_, gain_}; }
    std::string describe() const override { return "test plane"; }

private:
    cv::Mat_<double> plane_;
    std::vector<stimuli::GainSegment> gain_;
};

// Default configuration for a w x h array, tuner fixed, no outputs.
app::FullConfig test_config(int w, int h);

struct FrameAnalog {
    cv::Mat_<double> vpx_v, q_s, tint_s;
    double open_va_bound_v = -1;  // the open-switch model's Va bound of the frame (V); -1: none
};

struct SystemRun {
    std::vector<FrameAnalog> frames;
    std::vector<sc::TunedFrame> tuned;
    std::filesystem::path vcd;  // empty unless requested
    struct Probe {
        std::string name;
        int x, y;
        double final_vpx_v;
    };
    std::vector<Probe> probes;
};

// Elaborates and simulates (once per process): `frames` frames.
SystemRun run_system(const app::FullConfig& cfg, const cv::Mat_<double>& plane, int frames,
                     const std::string& vcd_name = "", const std::vector<std::array<int, 2>>& probes = {},
                     const std::vector<stimuli::GainSegment>& gain = {{0.0, 1.0}});

// Closed form of one frame for the same configuration and plane.
kernels::ClosedFormResult closed_form_for(const app::FullConfig& cfg, const cv::Mat_<double>& plane, double t_adj_s,
                                          const std::vector<stimuli::GainSegment>& gain = {{0.0, 1.0}});

}  // namespace sehdr::testing

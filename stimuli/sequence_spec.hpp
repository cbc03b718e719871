// Parsed form of the `sequence.*` config keys (see docs/models/stimuli.md).
//
// Frame indices count from 0.  Every item remembers where it came from
// (`origin`, e.g. "run.yaml:14" or "--set") so that errors found later, when
// make_stimulus loads files or checks geometry, still name the config entry.
#pragma once

#include "stimuli/scene_variants.hpp"

#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace sehdr::stimuli {

// sequence.files: one scene file per frame, replacing scene.file.
struct FileList {
    std::vector<std::string> paths;
    std::string origin;
};

// sequence.illumination: global gain keyframes.
struct IlluminationKey {
    int frame;
    double gain;
};
struct Illumination {
    Interpolation interpolation = Interpolation::linear;
    std::vector<IlluminationKey> keys;  // strictly increasing frames; empty = gain 1
    std::string origin;
};

// sequence.lights[i]: a rectangle whose light is multiplied by `gain` for
// frames in [on, off) (off < 0: never switches off).
struct RegionLight {
    int x = 0, y = 0, w = 0, h = 0;  // pixels of the array
    double gain = 1.0;
    int on = 0, off = -1;
    std::string origin;
};

// sequence.spots[i]: an added Gaussian spot (pixel-integrated), centre moving
// linearly from `from` at frame f0 to `to` at frame f1; absent outside [f0, f1].
struct Spot {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // centre, pixels of the array
    int f0 = 0, f1 = 0;
    double sigma_px = 1.0;
    double peak_a = 0.0;  // photocurrent at the centre of a pixel-centred spot (A)
    std::string origin;
};

// sequence.pan: the array-sized window moves linearly over the (larger) scene
// from `from` at frame f0 to `to` at frame f1, held outside; sub-pixel steps
// are area-sampled.  Needs scene.fit = crop.
struct Pan {
    bool enabled = false;
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // window top-left, scene pixels
    int f0 = 0, f1 = 0;
    std::string origin;
};

// sequence.flicker.*: in-frame illumination g(t) = 1 - depth + depth·(π/2)·|sin(π·f·t')|,
// t' = t + t_offset + frame_start, mean 1 over a period 1/f.
struct Flicker {
    double depth = 0.0;           // 0 = no flicker
    double frequency_hz = 100.0;  // light-output frequency (twice the mains frequency)
    int segments = 16;            // piecewise-constant segments per flicker period
    double t_offset_s = 0.0;      // waveform time at the start of frame 0
};

struct SequenceSpec {
    FileList files;
    Illumination illumination;
    std::vector<RegionLight> lights;
    std::vector<Spot> spots;
    Pan pan;
    Flicker flicker;
    double frame_period_s = 0.0;          // frame start spacing for flicker phase; 0 = t_max of the frame
    AfterEnd after_end = AfterEnd::loop;  // frames past the end of sequence.files
};

// Node parsers (throw config::ConfigError naming the key, item and origin).
FileList parse_files(const YAML::Node& node, const std::string& origin);
Illumination parse_illumination(const YAML::Node& node, const std::string& origin);
std::vector<RegionLight> parse_lights(const YAML::Node& node, const std::string& origin);
std::vector<Spot> parse_spots(const YAML::Node& node, const std::string& origin);
Pan parse_pan(const YAML::Node& node, const std::string& origin);

// Echo (flow-style YAML) for the config dump.
std::string show_files(const FileList& f);
std::string show_illumination(const Illumination& il);
std::string show_lights(const std::vector<RegionLight>& l);
std::string show_spots(const std::vector<Spot>& s);
std::string show_pan(const Pan& p);

}  // namespace sehdr::stimuli

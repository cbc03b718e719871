// YAML parsing and echo of the sequence.* node keys.
#include "stimuli/sequence_spec.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "config/param_registry.hpp"

namespace sehdr::stimuli {

namespace {

[[noreturn]] void fail(const std::string& where, const std::string& origin, const std::string& why)
{
    throw config::ConfigError(fmt::format("{} ({}): {}", where, origin, why));
}

std::string scalar_text(const YAML::Node& n)
{
    if (n.IsScalar()) return n.Scalar();
    YAML::Emitter e;
    e << YAML::Flow << n;
    return e.c_str();
}

double real(const YAML::Node& n, const std::string& where, const std::string& origin)
{
    if (!n.IsScalar()) fail(where, origin, fmt::format("expected a number, got '{}'", scalar_text(n)));
    double v;
    if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v))
        fail(where, origin, fmt::format("'{}' is not a finite number", n.Scalar()));
    return v;
}

int integer(const YAML::Node& n, const std::string& where, const std::string& origin)
{
    const double v = real(n, where, origin);
    if (v != std::floor(v) || std::fabs(v) > 1e9)
        fail(where, origin, fmt::format("'{}' is not an integer", n.Scalar()));
    return static_cast<int>(v);
}

void xy(const YAML::Node& n, const std::string& where, const std::string& origin, double& x, double& y)
{
    if (!n.IsSequence() || n.size() != 2) fail(where, origin, fmt::format("expected [x, y], got '{}'", scalar_text(n)));
    x = real(n[0], where + "[0]", origin);
    y = real(n[1], where + "[1]", origin);
}

void frame_pair(const YAML::Node& n, const std::string& where, const std::string& origin, int& f0, int& f1)
{
    if (!n.IsSequence() || n.size() != 2)
        fail(where, origin, fmt::format("expected [first_frame, last_frame], got '{}'", scalar_text(n)));
    f0 = integer(n[0], where + "[0]", origin);
    f1 = integer(n[1], where + "[1]", origin);
    if (f0 < 0) fail(where, origin, fmt::format("frame {} is negative", f0));
    if (f1 <= f0) fail(where, origin, fmt::format("frames [{}, {}] are not increasing", f0, f1));
}

void only_keys(const YAML::Node& n, const std::string& where, const std::string& origin,
               const std::set<std::string>& allowed)
{
    if (!n.IsMap()) fail(where, origin, fmt::format("expected a map, got '{}'", scalar_text(n)));
    for (const auto& kv : n) {
        const std::string k = kv.first.as<std::string>();
        if (!allowed.count(k)) {
            std::string list;
            for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
            fail(where + "." + k, origin, fmt::format("unknown key (allowed: {})", list));
        }
    }
}

void require(const YAML::Node& n, const std::string& where, const std::string& origin, const char* key)
{
    if (!n[key]) fail(where + "." + key, origin, "missing");
}

}  // namespace

FileList parse_files(const YAML::Node& node, const std::string& origin)
{
    const std::string where = "sequence.files";
    FileList f;
    f.origin = origin;
    if (!node || node.IsNull()) return f;
    if (node.IsSequence()) {
        for (std::size_t i = 0; i < node.size(); ++i) {
            const std::string wi = fmt::format("{}[{}]", where, i);
            if (!node[i].IsScalar() || node[i].Scalar().empty()) fail(wi, origin, "expected a file path");
            f.paths.push_back(node[i].Scalar());
        }
        return f;
    }
    if (node.IsMap()) {
        only_keys(node, where, origin, {"pattern", "first", "count"});
        require(node, where, origin, "pattern");
        require(node, where, origin, "count");
        const std::string pattern = node["pattern"].as<std::string>();
        // Exactly one integer conversion, nothing else that printf would read.
        int convs = 0;
        for (std::size_t i = 0; i < pattern.size(); ++i) {
            if (pattern[i] != '%') continue;
            if (i + 1 < pattern.size() && pattern[i + 1] == '%') {
                ++i;
                continue;
            }
            std::size_t j = i + 1;
            while (j < pattern.size() && (std::isdigit(static_cast<unsigned char>(pattern[j])) || pattern[j] == '0'))
                ++j;
            if (j >= pattern.size() || pattern[j] != 'd')
                fail(where + ".pattern", origin, fmt::format("'{}': only %d / %0Nd conversions are allowed", pattern));
            ++convs;
            i = j;
        }
        if (convs != 1)
            fail(where + ".pattern", origin, fmt::format("'{}' needs exactly one %d (e.g. frame_%04d.exr)", pattern));
        const int first = node["first"] ? integer(node["first"], where + ".first", origin) : 0;
        const int count = integer(node["count"], where + ".count", origin);
        if (first < 0) fail(where + ".first", origin, fmt::format("{} is negative", first));
        if (count < 1) fail(where + ".count", origin, fmt::format("{} must be >= 1", count));
        // Every file is decoded up front: a count beyond what can be held is a mistake.
        constexpr int max_files = 10000;
        if (count > max_files)
            fail(where + ".count", origin, fmt::format("{} files exceed the limit of {}", count, max_files));
        if (first > std::numeric_limits<int>::max() - count)
            fail(where + ".first", origin, fmt::format("{} + count {} overflows the frame number", first, count));
        for (int k = 0; k < count; ++k) {
            char buf[4096];
            std::snprintf(buf, sizeof buf, pattern.c_str(), first + k);
            f.paths.emplace_back(buf);
        }
        return f;
    }
    fail(where, origin,
         fmt::format("expected a list of paths or {{pattern, first, count}}, got '{}'", scalar_text(node)));
}

Illumination parse_illumination(const YAML::Node& node, const std::string& origin)
{
    const std::string where = "sequence.illumination";
    Illumination il;
    il.origin = origin;
    if (!node || node.IsNull()) return il;
    // yaml-cpp: Node::operator= writes through to the referenced node, so
    // re-point with reset(), never assign.
    const bool is_map = node.IsMap();
    YAML::Node keys;
    keys.reset(node);
    if (is_map) {
        only_keys(node, where, origin, {"interpolation", "keys"});
        require(node, where, origin, "keys");
        if (node["interpolation"]) {
            const auto text = node["interpolation"].as<std::string>();
            if (!from_name(text, il.interpolation))
                fail(where + ".interpolation", origin,
                     fmt::format("'{}' is not one of {}", text, name_list_text<Interpolation>()));
        }
        keys.reset(node["keys"]);
    }
    const std::string wk = is_map ? where + ".keys" : where;
    if (!keys.IsSequence())
        fail(wk, origin, fmt::format("expected a list of [frame, gain], got '{}'", scalar_text(keys)));
    for (std::size_t i = 0; i < keys.size(); ++i) {
        const std::string wi = fmt::format("{}[{}]", wk, i);
        if (!keys[i].IsSequence() || keys[i].size() != 2)
            fail(wi, origin, fmt::format("expected [frame, gain], got '{}'", scalar_text(keys[i])));
        IlluminationKey k{integer(keys[i][0], wi + "[0]", origin), real(keys[i][1], wi + "[1]", origin)};
        if (k.frame < 0) fail(wi, origin, fmt::format("frame {} is negative", k.frame));
        if (k.gain < 0.0) fail(wi, origin, fmt::format("gain {} is negative", k.gain));
        if (il.interpolation == Interpolation::log && !(k.gain > 0.0))
            fail(wi, origin, "log interpolation needs gains > 0");
        if (!il.keys.empty() && k.frame <= il.keys.back().frame)
            fail(wi, origin,
                 fmt::format("frame {} does not follow frame {}: key frames must be strictly increasing", k.frame,
                             il.keys.back().frame));
        il.keys.push_back(k);
    }
    return il;
}

std::vector<RegionLight> parse_lights(const YAML::Node& node, const std::string& origin)
{
    std::vector<RegionLight> out;
    if (!node || node.IsNull()) return out;
    if (!node.IsSequence())
        fail("sequence.lights", origin, fmt::format("expected a list of lights, got '{}'", scalar_text(node)));
    for (std::size_t i = 0; i < node.size(); ++i) {
        const std::string wi = fmt::format("sequence.lights[{}]", i);
        const YAML::Node n = node[i];
        only_keys(n, wi, origin, {"rect", "gain", "on", "off"});
        require(n, wi, origin, "rect");
        require(n, wi, origin, "gain");
        RegionLight l;
        l.origin = origin;
        const YAML::Node r = n["rect"];
        if (!r.IsSequence() || r.size() != 4)
            fail(wi + ".rect", origin, fmt::format("expected [x, y, width, height], got '{}'", scalar_text(r)));
        l.x = integer(r[0], wi + ".rect[0]", origin);
        l.y = integer(r[1], wi + ".rect[1]", origin);
        l.w = integer(r[2], wi + ".rect[2]", origin);
        l.h = integer(r[3], wi + ".rect[3]", origin);
        if (l.w < 1 || l.h < 1)
            fail(wi + ".rect", origin, fmt::format("width {} and height {} must be >= 1", l.w, l.h));
        l.gain = real(n["gain"], wi + ".gain", origin);
        if (l.gain < 0.0) fail(wi + ".gain", origin, fmt::format("{} is negative", l.gain));
        if (n["on"]) l.on = integer(n["on"], wi + ".on", origin);
        if (n["off"]) l.off = integer(n["off"], wi + ".off", origin);
        if (l.on < 0) fail(wi + ".on", origin, fmt::format("frame {} is negative", l.on));
        if (n["off"] && l.off <= l.on)
            fail(wi + ".off", origin, fmt::format("frame {} is not after on = {}", l.off, l.on));
        out.push_back(l);
    }
    return out;
}

std::vector<Spot> parse_spots(const YAML::Node& node, const std::string& origin)
{
    std::vector<Spot> out;
    if (!node || node.IsNull()) return out;
    if (!node.IsSequence())
        fail("sequence.spots", origin, fmt::format("expected a list of spots, got '{}'", scalar_text(node)));
    for (std::size_t i = 0; i < node.size(); ++i) {
        const std::string wi = fmt::format("sequence.spots[{}]", i);
        const YAML::Node n = node[i];
        only_keys(n, wi, origin, {"from", "to", "frames", "sigma", "peak"});
        require(n, wi, origin, "from");
        require(n, wi, origin, "peak");
        Spot s;
        s.origin = origin;
        xy(n["from"], wi + ".from", origin, s.x0, s.y0);
        s.x1 = s.x0, s.y1 = s.y0;
        if (n["to"]) {
            if (!n["frames"]) fail(wi + ".frames", origin, "a moving spot (with 'to') needs [first_frame, last_frame]");
            xy(n["to"], wi + ".to", origin, s.x1, s.y1);
        }
        if (n["frames"])
            frame_pair(n["frames"], wi + ".frames", origin, s.f0, s.f1);
        else
            s.f0 = 0, s.f1 = std::numeric_limits<int>::max();
        if (n["sigma"]) s.sigma_px = real(n["sigma"], wi + ".sigma", origin);
        // Bounds keep the pixel-integrated profile finite (erf differences, 6-sigma reach in int).
        if (!(s.sigma_px >= 1e-3 && s.sigma_px <= 1e5))
            fail(wi + ".sigma", origin, fmt::format("{} px is out of range [0.001, 1e+05] (pixels)", s.sigma_px));
        s.peak_a = real(n["peak"], wi + ".peak", origin);
        if (s.peak_a < 0.0) fail(wi + ".peak", origin, fmt::format("{} A is negative", s.peak_a));
        if (s.peak_a > 1e-3)
            fail(wi + ".peak", origin, fmt::format("{} A is out of range [0, 0.001] (a pixel photocurrent)", s.peak_a));
        out.push_back(s);
    }
    return out;
}

Pan parse_pan(const YAML::Node& node, const std::string& origin)
{
    const std::string where = "sequence.pan";
    Pan p;
    p.origin = origin;
    if (!node || node.IsNull()) return p;
    only_keys(node, where, origin, {"from", "to", "frames"});
    require(node, where, origin, "from");
    require(node, where, origin, "to");
    require(node, where, origin, "frames");
    xy(node["from"], where + ".from", origin, p.x0, p.y0);
    xy(node["to"], where + ".to", origin, p.x1, p.y1);
    frame_pair(node["frames"], where + ".frames", origin, p.f0, p.f1);
    // Offsets address pixels of a scene of at most 16384 x 16384 px (a builtin scene
    // grows to hold the path): bound them before anything is generated.
    for (double v : {p.x0, p.y0, p.x1, p.y1}) {
        if (v < 0.0) fail(where, origin, fmt::format("window offset {} is negative", v));
        if (!(v <= 16384.0)) fail(where, origin, fmt::format("window offset {} exceeds the limit of 16384 px", v));
    }
    p.enabled = true;
    return p;
}

std::string show_files(const FileList& f)
{
    YAML::Emitter e;
    e << YAML::Flow << f.paths;
    return e.c_str();
}

std::string show_illumination(const Illumination& il)
{
    YAML::Emitter e;
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "interpolation" << YAML::Value << name(il.interpolation)
      << YAML::Key << "keys" << YAML::Value << YAML::BeginSeq;
    for (const auto& k : il.keys) e << YAML::BeginSeq << k.frame << k.gain << YAML::EndSeq;
    e << YAML::EndSeq << YAML::EndMap;
    return e.c_str();
}

std::string show_lights(const std::vector<RegionLight>& l)
{
    YAML::Emitter e;
    e << YAML::Flow << YAML::BeginSeq;
    for (const auto& x : l) {
        e << YAML::BeginMap << YAML::Key << "rect" << YAML::Value << YAML::BeginSeq << x.x << x.y << x.w << x.h
          << YAML::EndSeq << YAML::Key << "gain" << YAML::Value << x.gain << YAML::Key << "on" << YAML::Value << x.on;
        if (x.off >= 0) e << YAML::Key << "off" << YAML::Value << x.off;
        e << YAML::EndMap;
    }
    e << YAML::EndSeq;
    return e.c_str();
}

std::string show_spots(const std::vector<Spot>& s)
{
    YAML::Emitter e;
    e << YAML::Flow << YAML::BeginSeq;
    for (const auto& x : s) {
        e << YAML::BeginMap << YAML::Key << "from" << YAML::Value << YAML::BeginSeq << x.x0 << x.y0 << YAML::EndSeq
          << YAML::Key << "to" << YAML::Value << YAML::BeginSeq << x.x1 << x.y1 << YAML::EndSeq;
        if (x.f1 != std::numeric_limits<int>::max())
            e << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq << x.f0 << x.f1 << YAML::EndSeq;
        e << YAML::Key << "sigma" << YAML::Value << x.sigma_px << YAML::Key << "peak" << YAML::Value << x.peak_a
          << YAML::EndMap;
    }
    e << YAML::EndSeq;
    return e.c_str();
}

std::string show_pan(const Pan& p)
{
    if (!p.enabled) return "~";
    YAML::Emitter e;
    e << YAML::Flow << YAML::BeginMap << YAML::Key << "from" << YAML::Value << YAML::BeginSeq << p.x0 << p.y0
      << YAML::EndSeq << YAML::Key << "to" << YAML::Value << YAML::BeginSeq << p.x1 << p.y1 << YAML::EndSeq << YAML::Key
      << "frames" << YAML::Value << YAML::BeginSeq << p.f0 << p.f1 << YAML::EndSeq << YAML::EndMap;
    return e.c_str();
}

}  // namespace sehdr::stimuli

// Registry integration: every key registered and documented, YAML and --set
// reach SceneConfig, bad sequence entries name the key and file, and the
// example fragments in stimuli/configs load.
#include <catch2/catch.hpp>

#include <filesystem>

#include "config/param_registry.hpp"
#include "sc_test_support.hpp"
#include "stimuli/stimulus.hpp"

using namespace sehdr::stimuli;
using Catch::Matchers::Contains;
using sehdr::config::Registry;

TEST_CASE("every stimulus key is registered with its default and a description", "[stimuli][params]")
{
    Registry reg;
    SceneConfig c;
    register_scene_params(reg, c);
    for (const char* k : {"scene.file",
                          "scene.units",
                          "scene.fit",
                          "scene.crop_x",
                          "scene.crop_y",
                          "scene.mean_photocurrent",
                          "scene.scale",
                          "scene.seed",
                          "scene.builtin.span_db",
                          "scene.builtin.steps",
                          "scene.builtin.log_sigma",
                          "scene.builtin.correlation",
                          "scene.builtin.bright_fraction",
                          "scene.builtin.texture",
                          "pixel.pitch",
                          "pixel.fill_factor",
                          "pixel.quantum_efficiency",
                          "optics.f_number",
                          "optics.transmission",
                          "optics.photon_flux_per_lux",
                          "sequence.files",
                          "sequence.illumination",
                          "sequence.lights",
                          "sequence.spots",
                          "sequence.pan",
                          "sequence.flicker.depth",
                          "sequence.flicker.frequency",
                          "sequence.flicker.segments",
                          "sequence.flicker.t_offset",
                          "sequence.frame_period",
                          "sequence.after_end"}) {
        INFO(k);
        const auto* p = reg.find(k);
        REQUIRE(p != nullptr);
        CHECK_FALSE(p->description().empty());
    }
    CHECK(reg.find("scene.file")->default_text() == "builtin:room");
    CHECK(reg.find("scene.units")->default_text() == "relative");
    CHECK(reg.find("scene.fit")->default_text() == "resize");
    CHECK(c.mean_photocurrent_a == 1.5e-12);
    CHECK(c.radiometry.pitch_m == 19.6e-6);
}

TEST_CASE("YAML sections and --set reach the scene config", "[stimuli][params]")
{
    Registry reg;
    SceneConfig c;
    register_scene_params(reg, c);
    reg.load_yaml_text(R"(
scene:
  file: builtin:step_wedge
  builtin: {steps: 6, span_db: 50}
pixel: {pitch: 10.0e-6}
sequence:
  illumination: {interpolation: step, keys: [[0, 1], [2, 10]]}
  lights: [{rect: [0, 0, 4, 4], gain: 3, on: 1}]
  flicker: {depth: 0.5, segments: 4}
)",
                       "run.yaml");
    reg.set_assignment("scene.units=luminance");
    CHECK(c.file == "builtin:step_wedge");
    CHECK(c.builtin.steps == 6);
    CHECK(c.radiometry.pitch_m == 10e-6);
    CHECK(c.units == sehdr::stimuli::SceneUnits::luminance);
    REQUIRE(c.sequence.illumination.keys.size() == 2);
    CHECK(c.sequence.lights.at(0).gain == 3.0);
    CHECK(c.sequence.flicker.segments == 4);
    const auto src = make_stimulus(c, 60, 8);
    const auto f2 = src->frame(2, 0.1);
    CHECK(span_db(src->frame(0, 0.1).photocurrent_a) == Approx(50.0).epsilon(1e-12));
    CHECK(f2.gain.size() >= 40);  // 0.1 s of 100 Hz at 4 segments per period
}

TEST_CASE("bad sequence entries in YAML name the key and the config file", "[stimuli][params][errors]")
{
    Registry reg;
    SceneConfig c;
    register_scene_params(reg, c);
    CHECK_THROWS_WITH(reg.load_yaml_text("sequence:\n  lights:\n    - {rect: [0, 0, 1, 1], gian: 2}\n", "bad.yaml"),
                      Contains("sequence.lights[0].gian") && Contains("bad.yaml"));
    CHECK_THROWS_WITH(reg.load_yaml_text("sequence:\n  illumination: [[4, 1], [2, 1]]\n", "bad2.yaml"),
                      Contains("sequence.illumination[1]") && Contains("bad2.yaml"));
    CHECK_THROWS_WITH(reg.load_yaml_text("sequence:\n  flicker: {deph: 1}\n", "bad3.yaml"),
                      Contains("sequence.flicker.deph"));
    CHECK_THROWS_WITH(reg.load_yaml_text("scene:\n  units: lux\n", "bad4.yaml"), Contains("scene.units"));
}

TEST_CASE("example fragments in stimuli/configs load and build", "[stimuli][params]")
{
    const std::filesystem::path dir = STIMULI_CONFIG_DIR;
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        if (e.path().extension() != ".yaml") continue;
        INFO(e.path());
        Registry reg;
        SceneConfig c;
        register_scene_params(reg, c);
        REQUIRE_NOTHROW(reg.load_yaml_file(e.path().string()));
        ++n;
        // Fragments over builtin scenes must build; file-based ones need their files.
        if (c.file.rfind("builtin:", 0) == 0 && c.sequence.files.paths.empty()) {
            const auto src = make_stimulus(c, 320, 240);
            CHECK(src->frame(12, 0.1).photocurrent_a.cols == 320);
        }
    }
    CHECK(n >= 6);
}

// Bounded random-input drivers (run in CI, also under ASan/UBSan): the YAML /
// --set path and the scene readers get mutated inputs; each must end in a
// valid result or a config::ConfigError, never another exception, a crash,
// undefined behaviour or an allocation beyond the documented limits.
#include "app/full_config.hpp"
#include "app/run_command.hpp"
#include "config/param_registry.hpp"
#include "stimuli/image_header.hpp"
#include "stimuli/scene_file.hpp"

#include "reliability_support.hpp"

#include <catch2/catch.hpp>
#include <opencv2/imgcodecs.hpp>

#include <random>

using namespace sehdr;
using namespace sehdr::testing;
namespace fs = std::filesystem;

namespace {

// Tokens that steer mutations towards the parser's edges.
const std::vector<std::string> tokens = {"{",
                                         "}",
                                         "[",
                                         "]",
                                         ":",
                                         ",",
                                         "-",
                                         "---",
                                         "\n",
                                         "  ",
                                         "'",
                                         "\"",
                                         "&a",
                                         "*a",
                                         "!!str",
                                         "~",
                                         "null",
                                         "nan",
                                         ".inf",
                                         "-.inf",
                                         "1e308",
                                         "-1e308",
                                         "1e-320",
                                         "0",
                                         "-1",
                                         "2147483648",
                                         "9223372036854775808",
                                         "abc",
                                         "true",
                                         "array",
                                         "width",
                                         "pixel",
                                         "v_mid",
                                         "sequence",
                                         "lights",
                                         "rect",
                                         "probes",
                                         "name",
                                         "x",
                                         "y",
                                         "keys",
                                         "flicker",
                                         "frequency",
                                         "segments",
                                         "spots",
                                         "sigma",
                                         "peak",
                                         "pan",
                                         "files",
                                         "pattern",
                                         "count",
                                         "%d",
                                         "<<",
                                         "? ",
                                         "|",
                                         ">",
                                         "#",
                                         "\t",
                                         "\xff",
                                         "\xc3\x28",
                                         std::string(1, '\0')};

std::string mutate(std::string s, std::mt19937_64& rng)
{
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
        const std::size_t at = s.empty() ? 0 : rng() % (s.size() + 1);
        switch (rng() % 4) {
        case 0: s.insert(at, tokens[rng() % tokens.size()]); break;
        case 1:
            if (!s.empty()) s.erase(std::min(at, s.size() - 1), 1 + rng() % 8);
            break;
        case 2:
            if (!s.empty()) s[std::min(at, s.size() - 1)] = char(rng() % 256);
            break;
        default: {  // duplicate a slice
            if (s.empty()) break;
            const std::size_t a = rng() % s.size(), n = 1 + rng() % std::min<std::size_t>(40, s.size() - a);
            s.insert(at, s.substr(a, n));
        }
        }
    }
    return s;
}

std::vector<std::string> corpus()
{
    std::vector<std::string> c{app::default_scenario_yaml()};
    for (const char* d : {"stimuli/configs", "stimuli/scenarios", "stimuli/presets"})
        for (const auto& e : fs::directory_iterator(fs::path(SEHDR_SOURCE_DIR) / d))
            if (e.path().extension() == ".yaml") c.push_back(read_file(e.path()));
    return c;
}

}  // namespace

TEST_CASE("fuzz: mutated YAML configs and --set values end in a valid config or a ConfigError", "[reliability][fuzz]")
{
    const auto seeds = corpus();
    REQUIRE(seeds.size() >= 5);
    std::mt19937_64 rng(20261215);
    int accepted = 0, refused = 0;
    const int iterations = 3000;
    for (int i = 0; i < iterations; ++i) {
        std::string yaml = mutate(seeds[rng() % seeds.size()], rng);
        config::Registry reg;
        app::FullConfig cfg;
        app::register_all(reg, cfg);
        std::string assignment;
        try {
            reg.load_yaml_text(yaml, "fuzz.yaml");
            // And a random --set built from a real key and a mutated value.
            const auto& params = reg.params();
            const auto& p = params[rng() % params.size()];
            assignment = p->key() + "=" + mutate(p->value_text(), rng);
            reg.set_assignment(assignment);
            app::validate_all(cfg);
            ++accepted;
        } catch (const config::ConfigError& e) {
            ++refused;
            const std::string m = e.what();
            INFO(m);
            CHECK_FALSE(m.empty());
        } catch (const std::exception& e) {
            INFO("iteration " << i << ": " << e.what() << "\n--- --set ---\n"
                              << assignment << "\n--- input ---\n"
                              << yaml);
            FAIL("an exception other than ConfigError");
        }
    }
    INFO("accepted " << accepted << ", refused " << refused);
    CHECK(accepted + refused == iterations);
    CHECK(refused > iterations / 4);  // the mutations do reach the checks
}

TEST_CASE("fuzz: mutated and truncated scene files end in a plane or a ConfigError", "[reliability][fuzz]")
{
    const auto dir = fresh_dir("fuzz-scenes");
    // Seeds: one small valid file per supported format.
    cv::Mat_<cv::Vec3f> rgb(7, 9);
    cv::Mat_<std::uint16_t> mono(6, 5);
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x) rgb(y, x) = cv::Vec3f(0.1f + x, 0.2f + y, 0.3f + x * y);
    for (int y = 0; y < mono.rows; ++y)
        for (int x = 0; x < mono.cols; ++x) mono(y, x) = std::uint16_t(100 * x + y);
    std::vector<fs::path> seeds;
    for (const auto& [name, img] : std::vector<std::pair<std::string, cv::Mat>>{
             {"s.hdr", rgb}, {"s.exr", rgb}, {"s.tiff", rgb}, {"s.png", mono}, {"m.tiff", mono}}) {
        const auto p = dir / name;
        REQUIRE(cv::imwrite(p.string(), img));
        seeds.push_back(p);
    }
    for (const auto& s : seeds) CHECK_NOTHROW(stimuli::load_scene_file(s.string(), "scene.file"));

    std::mt19937_64 rng(7);
    int decoded = 0, refused = 0;
    const int iterations = 400;
    for (int i = 0; i < iterations; ++i) {
        const auto& seed = seeds[rng() % seeds.size()];
        std::string bytes = read_file(seed);
        switch (rng() % 3) {
        case 0: bytes.resize(rng() % bytes.size()); break;  // truncated
        case 1:                                             // bytes flipped, mostly in the header
            for (int k = 0; k < 1 + int(rng() % 6); ++k)
                bytes[rng() % std::min<std::size_t>(bytes.size(), 96)] = char(rng());
            break;
        default:  // a header field set to a huge value
            for (int k = 0; k < 4; ++k) bytes[8 + rng() % std::min<std::size_t>(bytes.size() - 8, 64)] = char(0x7f);
        }
        const auto p = dir / ("m" + std::to_string(i) + seed.extension().string());
        write_file(p, bytes);
        if (const auto dims = stimuli::read_image_dims(p.string())) {
            CHECK(dims->width * 0 == 0);  // parsed without overflow traps (UBSan)
        }
        try {
            const auto plane = stimuli::load_scene_file(p.string(), "scene.file");
            CHECK(plane.total() <= std::size_t(stimuli::max_scene_pixels));
            ++decoded;
        } catch (const config::ConfigError&) {
            ++refused;
        } catch (const std::exception& e) {
            FAIL("iteration " << i << " (" << p << "): " << e.what());
        }
        fs::remove(p);
    }
    INFO("decoded " << decoded << ", refused " << refused);
    CHECK(decoded + refused == iterations);
    CHECK(refused > 0);
}

// `sehdr characterize` against the EMVA 1288 reference implementation
// (EMVA1288/emva1288, GPL-3.0, in ../shared/tools/emva1288): the reference is
// only run, on the series the project exports, never linked or copied.  Skipped
// with a message on a fresh clone without ../shared.  One simulation per TEST_CASE.
#include "app/characterize_command.hpp"
#include "app/full_config.hpp"
#include "app/subprocess.hpp"
#include "config/param_registry.hpp"
#include "noise/emva_analysis.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>

using namespace sehdr;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

fs::path reference_src()
{
#ifdef SEHDR_SHARED_DIR
    fs::path p = fs::path(SEHDR_SHARED_DIR) / "tools" / "emva1288" / "src";
    if (fs::is_directory(p / "emva1288") && fs::exists("/usr/bin/python3")) return p;
#endif
    return {};
}

#define SKIP_WITHOUT_REFERENCE()                                                                                       \
    do {                                                                                                               \
        if (reference_src().empty()) {                                                                                 \
            WARN("SKIPPED: ../shared/tools/emva1288 (or /usr/bin/python3) is absent; this test "                       \
                 "compares with the EMVA 1288 reference implementation");                                              \
            return;                                                                                                    \
        }                                                                                                              \
    } while (0)

// Runs scripts/compare_emva_reference.py (the reference on the exported
// series, the side-by-side table, exit 1 outside the promised agreement);
// returns the reference's figures.
json run_reference(const fs::path& dir, const app::Characterization& c)
{
    {
        std::ofstream f(dir / "characterization.json");
        f << c.json.dump();
    }
    app::SpawnOptions opt;
    opt.stdout_file = opt.stderr_file = dir / "reference.log";
    opt.timeout = std::chrono::seconds(300);
    const auto res =
        app::run_process({"/usr/bin/python3", std::string(SEHDR_SOURCE_DIR) + "/scripts/compare_emva_reference.py",
                          reference_src().string(), dir.string(), "--json", (dir / "reference.json").string()},
                         opt);
    std::ifstream log(dir / "reference.log");
    const std::string text((std::istreambuf_iterator<char>(log)), {});
    INFO("compare_emva_reference.py (" << res.describe() << "):\n" << text);
    CHECK(text.find("OUTSIDE") == std::string::npos);
    REQUIRE(res.ok());
    std::ifstream f(dir / "reference.json");
    return json::parse(f);
}

void check_against_reference(const app::Characterization& c, const json& ref)
{
    const json& j = c.json;
    INFO("reference: " << ref.dump());
    INFO("sehdr: K " << c.K_dn_per_e << ", sat " << c.saturation_e << " e-, dark " << c.dark_noise_e << " e-, DR "
                     << j["dynamic_range_db"]);
    // The tolerances of the contract...
    CHECK(c.K_dn_per_e == Approx(double(ref["K"])).epsilon(0.05));
    CHECK(c.saturation_e == Approx(double(ref["u_e_sat"])).epsilon(0.10));
    CHECK(c.dark_noise_e == Approx(double(ref["sigma_d"])).epsilon(0.10));
    CHECK(std::fabs(double(j["dynamic_range_db"]) - double(ref["DR_dB"])) < 1.0);
    // ...and, since both compute the standard's way on the same images, far
    // tighter agreement point by point.
    CHECK(j["fits"]["saturation_index"] == int(double(ref["index_u_ysat"])));
    CHECK(c.K_dn_per_e == Approx(double(ref["K"])).epsilon(1e-6));
    CHECK(c.eta == Approx(double(ref["QE_percent"]) / 100).epsilon(1e-6));
    CHECK(double(j["temporal_dark_noise_dn"]) == Approx(double(ref["sigma_y_dark"])).epsilon(1e-9));
    CHECK(c.dark_noise_e == Approx(double(ref["sigma_d"])).epsilon(1e-6));
    CHECK(c.saturation_e == Approx(double(ref["u_e_sat"])).epsilon(1e-6));
    CHECK(double(j["absolute_sensitivity_threshold_e"]) == Approx(double(ref["u_e_min"])).epsilon(0.002));
    CHECK(double(j["dynamic_range_db"]) == Approx(double(ref["DR_dB"])).margin(0.01));
    CHECK(double(j["snr_max_db"]) == Approx(double(ref["SNR_max_dB"])).epsilon(1e-6));
    CHECK(double(j["dsnu_e"]) == Approx(double(ref["DSNU"])).epsilon(1e-6));
    CHECK(double(j["prnu_percent"]) == Approx(double(ref["PRNU"])).epsilon(1e-6));
    CHECK(double(j["linearity_error_min_percent"]) == Approx(double(ref["LE_min"])).margin(1e-6));
    CHECK(double(j["linearity_error_max_percent"]) == Approx(double(ref["LE_max"])).margin(1e-6));
}

app::FullConfig prototype()
{
    config::Registry reg;
    app::FullConfig cfg;
    app::CharacterizeArgs a;
    a.preset = "prototype";
    app::load_characterize_config(reg, cfg, a);
    return cfg;
}

}  // namespace

TEST_CASE("characterize prototype (8 bit, quantization-limited): the standard's figures equal the reference's",
          "[noise][emva][reference]")
{
    SKIP_WITHOUT_REFERENCE();
    const auto dir = testing::scratch_dir("emva-ref-prototype");
    const auto c = app::characterize(prototype(), dir, true);
    const json ref = run_reference(dir, c);
    CHECK(c.dark_noise_quantization_limited);
    check_against_reference(c, ref);
    fs::remove_all(dir);
}

TEST_CASE("characterize at 12 bit with mismatch (not quantization-limited): the figures equal the reference's",
          "[noise][emva][reference]")
{
    SKIP_WITHOUT_REFERENCE();
    config::Registry reg;
    app::FullConfig cfg;
    app::register_all(reg, cfg);
    cfg.core.array.width = 96;
    cfg.core.array.height = 64;
    cfg.core.adc.bits = 12;
    cfg.core.adc.v_dark_v = 1.53;
    cfg.core.adc.v_sat_v = 0.3;
    cfg.core.sequencer.t_row_s = 1e-6;
    cfg.core.effects.noise_enabled = true;
    cfg.core.effects.mismatch_enabled = true;
    const auto dir = testing::scratch_dir("emva-ref-12bit");
    const auto c = app::characterize(cfg, dir, true);
    const json ref = run_reference(dir, c);
    CHECK_FALSE(c.dark_noise_quantization_limited);
    check_against_reference(c, ref);
    fs::remove_all(dir);
}

TEST_CASE("characterize prototype: the quantization-corrected K and dark noise recover the analytic values",
          "[noise][emva]")
{
    // Runs without the reference: the project's own estimates against the
    // closed-form gain and noise budget of the model (docs section 3.3).
    const auto c = app::characterize(prototype(), {}, true);
    const json& bs = c.json["beyond_standard"];
    INFO(bs.dump(1));
    INFO("standard K " << c.K_dn_per_e << ", analytic " << c.K_analytic);
    REQUIRE(bs["converged"].get<bool>());
    CHECK(c.K_quantization_corrected == Approx(c.K_analytic).epsilon(0.04));  // the standard: +20 %
    CHECK(c.dark_noise_quantization_corrected_e == Approx(c.dark_noise_analytic_e).epsilon(0.15));
    CHECK(std::fabs(c.K_dn_per_e / c.K_analytic - 1) > 0.1);  // what the correction is for
    // The standard's figure is the quantization limit, above the physical noise.
    CHECK(c.dark_noise_quantization_limited);
    CHECK(c.dark_noise_e > 1.5 * c.dark_noise_analytic_e);
    // The printed summary states the limit as a limit, never "0 e-".
    const std::string s = app::summary_text(c, "OUT");
    INFO(s);
    CHECK(s.find("quantization-limited") != std::string::npos);
    CHECK(s.find("<= ") != std::string::npos);
    CHECK(s.find(" 0 e-") == std::string::npos);
}

TEST_CASE(
    "characterize 8 bit without mismatch: the quantization-aware fit is exact where the standard is 30 percent off",
    "[noise][emva]")
{
    // Uniform pixels (normal level spread assumption holds exactly): the fit
    // recovers the closed-form gain and noise budget to the sample's accuracy.
    auto cfg = prototype();
    cfg.core.effects.mismatch_enabled = false;
    cfg.core.array.width = 160;
    cfg.core.array.height = 120;
    const auto c = app::characterize(cfg, {}, true);
    INFO(c.json["beyond_standard"].dump(1));
    INFO("standard K " << c.K_dn_per_e << ", analytic " << c.K_analytic);
    CHECK(c.dark_noise_quantization_limited);
    CHECK(std::fabs(c.K_dn_per_e / c.K_analytic - 1) > 0.2);
    CHECK(c.K_quantization_corrected == Approx(c.K_analytic).epsilon(0.01));
    CHECK(c.dark_noise_quantization_corrected_e == Approx(c.dark_noise_analytic_e).epsilon(0.05));
}

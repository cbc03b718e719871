// The EMVA 1288 testbench against the analytic figures (one simulation per TEST_CASE).
#include "app/characterize_command.hpp"
#include "app/full_config.hpp"
#include "app/subprocess.hpp"
#include "config/param_registry.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

using namespace sehdr;

namespace {

app::FullConfig small_config(int bits, bool mismatch, int w = 64, int h = 48)
{
    config::Registry reg;
    app::FullConfig c;
    app::register_all(reg, c);
    c.core.array.width = w;
    c.core.array.height = h;
    c.core.adc.bits = bits;
    c.core.adc.v_dark_v = 1.53;  // black-level offset: the dark noise is not clipped at code 0
    c.core.adc.v_sat_v = 0.3;
    c.core.sequencer.t_row_s = 1e-6;
    c.core.effects.noise_enabled = true;
    c.core.effects.mismatch_enabled = mismatch;
    return c;
}

}  // namespace

TEST_CASE("characterize at 12 bit: K and QE within 3 percent, saturation within 5 percent of the analytic values",
          "[noise][emva]")
{
    // 128 x 96 pixels: each point's variance is known to sqrt(2/N) = 1.3 %,
    // so the fitted K to well under 3 %.
    const auto c = small_config(12, false, 128, 96);
    const auto r = app::characterize(c, {}, true);
    INFO(r.json.dump(1).substr(0, 3000));
    CHECK(r.K_dn_per_e == Approx(r.K_analytic).epsilon(0.03));
    // The standard takes saturation at the variance maximum (found from the
    // top): each point's variance is known to sqrt(2/N) = 1.3 %, more than it
    // grows per step, so the maximum lands up to a few steps before the mean
    // reaches the top code.
    CHECK(r.saturation_e == Approx(r.saturation_analytic_e).epsilon(0.05));
    CHECK(r.saturation_e < r.saturation_analytic_e * 1.01);
    CHECK(r.eta == Approx(r.eta_analytic).epsilon(0.03));
    // Not quantization-limited at 12 bits: the quantization-aware fit and the
    // standard's treatment (two independent estimators) agree.
    CHECK_FALSE(r.dark_noise_quantization_limited);
    CHECK(r.K_quantization_corrected == Approx(r.K_dn_per_e).epsilon(0.02));
    CHECK(r.dark_noise_quantization_corrected_e == Approx(r.dark_noise_e).epsilon(0.05));
    // Shot noise: at every point below 70 % of saturation the variance over
    // the mean (dark removed) is K, within the statistical bound of the sample.
    const double var_d = r.json["dark"]["var_dn2"], mu_d = r.json["dark"]["mean_dn"];
    const double sat_dn = r.saturation_analytic_e * r.K_analytic;
    const double n = 128 * 96;
    int checked = 0;
    for (const auto& p : r.json["points"]) {
        const double mu = double(p["mean_dn"]) - mu_d;
        if (mu < 0.1 * sat_dn || mu > 0.7 * sat_dn) continue;
        const double var = double(p["var_dn2"]);
        const double bound = 5 * var * std::sqrt(2.0 / (2 * n - 1)) + 0.5 * var_d / n;  // pair variance
        CHECK(std::fabs((var - var_d) - r.K_analytic * mu) <= bound);
        ++checked;
    }
    CHECK(checked > 20);
    // The temporal dark noise: kTC on C_px, read noise, dark shot noise (no quantization limit at 12 bit).
    const double cpx = c.core.pixel.c_px_f, q = 1.602176634e-19;
    const double kt_e = std::sqrt(1.380649e-23 * 300 / cpx) * cpx / q, rd_e = 0.45e-3 * cpx / q;
    const double dark_e = 0.5e-15 * 0.1 / q;
    CHECK(r.dark_noise_e == Approx(std::sqrt(kt_e * kt_e + rd_e * rd_e + dark_e)).epsilon(0.08));
    CHECK(r.dark_noise_analytic_e == Approx(std::sqrt(kt_e * kt_e + rd_e * rd_e + dark_e)).epsilon(0.01));
}

TEST_CASE("characterize with mismatch: PRNU and DSNU seen, emva1288 descriptor, histograms and plots written",
          "[noise][emva][files]")
{
    auto c = small_config(10, true);
    const auto dir = std::filesystem::temp_directory_path() / ("sehdr_char_" + std::to_string(getpid()));
    sehdr::testing::remove_on_success(dir);
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const auto r = app::characterize(c, dir, true);
    CHECK(double(r.json["prnu_percent"]) == Approx(1.0).epsilon(0.25));
    CHECK(double(r.json["dsnu_e"]) > 0);
    std::ifstream f(dir / "emva1288" / "emva1288_descriptor.txt");
    REQUIRE(f);
    std::string line;
    std::vector<std::string> lines;
    while (std::getline(f, line))
        if (!line.empty() && line[0] != '#') lines.push_back(line);
    REQUIRE(lines.size() > 10);
    CHECK(lines[0] == "v 4.0");
    CHECK(lines[1] == "n 10 64 48");
    int b = 0, d = 0;
    for (std::size_t i = 0; i < lines.size(); ++i) {
        if (lines[i][0] == 'b' || lines[i][0] == 'd') {
            (lines[i][0] == 'b' ? b : d)++;
            int imgs = 0;
            for (std::size_t k = i + 1; k < lines.size() && lines[k][0] == 'i'; ++k) {
                ++imgs;
                CHECK(std::filesystem::exists(dir / "emva1288" / lines[k].substr(2)));
            }
            CHECK(imgs >= 2);
        }
    }
    CHECK(b >= 50);
    CHECK(d == 2);  // temporal pair and spatial series
    // The histograms cover every pixel once; the plot script draws all five figures.
    long long n_dsnu = 0, n_prnu = 0;
    for (const auto& v : r.json["histograms"]["dsnu"]["counts"]) n_dsnu += v.get<long long>();
    for (const auto& v : r.json["histograms"]["prnu"]["counts"]) n_prnu += v.get<long long>();
    CHECK(n_dsnu == 64 * 48);
    CHECK(n_prnu == 64 * 48);
    CHECK(r.json["hdr"]["per_t_adj"].size() > 10);
    {
        std::ofstream j(dir / "characterization.json");
        j << r.json.dump();
    }
    sehdr::app::SpawnOptions opt;
    opt.stdout_file = opt.stderr_file = dir / "plot.log";
    const auto res = sehdr::app::run_process({"/usr/bin/python3",
                                              std::string(SEHDR_SOURCE_DIR) + "/scripts/plot_characterization.py",
                                              (dir / "characterization.json").string(), dir.string()},
                                             opt);
    std::ifstream log(dir / "plot.log");
    INFO(std::string((std::istreambuf_iterator<char>(log)), {}));
    REQUIRE(res.ok());
    for (const char* png :
         {"photon_transfer.png", "snr.png", "responsivity.png", "nonuniformity.png", "hdr_dynamic_range.png"}) {
        INFO(png);
        CHECK(std::filesystem::file_size(dir / png) > 10000);
    }
    std::filesystem::remove_all(dir);
}

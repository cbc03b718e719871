// energy_j of every run: last column of frames.csv, in summary.json, and
// the pixel-array terms against planes dumped by the same run.
#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstdlib>
#include <fstream>

using namespace sehdr::testing;

namespace {

double num(const CsvRow& r, const char* k) { return std::stod(r.at(k)); }

nlohmann::json summary(const std::filesystem::path& out)
{
    std::ifstream f(out / "summary.json");
    return nlohmann::json::parse(f);
}

const std::string small_cfg = "array: {width: 64, height: 48}\n"
                              "pixel: {v_mid: 1.0}\n"
                              "tuner: {policy: fixed}\n"
                              "run: {frames: 2}\n"
                              "output: {plots: false, png_every: 0}\n";

}  // namespace

TEST_CASE("energy_j is the last frames.csv column and adds up in summary.json", "[energy][cli]")
{
    const auto dir = scratch_dir("energy-columns");
    write_text(dir / "c.yaml", small_cfg);
    const auto r = run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "out").string() +
                           " --set sequencer.t_adj=0.004");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    std::ifstream f(dir / "out" / "frames.csv");
    std::string header;
    std::getline(f, header);
    CHECK(header.substr(header.size() - 9) == ",energy_j");
    CHECK(header.rfind("frame,t_adj_s,sat_pixels,corr,tuner_phase,mean_code,", 0) == 0);  // old readers keep working
    const auto rows = read_csv((dir / "out" / "frames.csv").string());
    REQUIRE(rows.size() == 2);
    const auto j = summary(dir / "out");
    double total = 0;
    for (const auto& row : rows) {
        CHECK(num(row, "energy_j") > 0);
        total += num(row, "energy_j");
    }
    CHECK(j["energy_j"]["total"].get<double>() == Approx(total).epsilon(1e-12));
    CHECK(j["energy_j_per_frame"].size() == 2);
    // The breakdown of the last frame: I/O terms by hand (64x48, 8 bits, default coefficients).
    const auto& b = j["energy_j"]["last_frame_breakdown"];
    CHECK(b["adc"].get<double>() == Approx(64 * 48 * 0.5e-12 * 256));
    CHECK(b["readout"].get<double>() == Approx(64 * 48 * 8 * 30e-12));
    CHECK(b["host_link"].get<double>() == Approx(64 * 48 * 8 * 100e-12));
    // 25 pulses per frame at T_adj = 4 ms over T_max = 100 ms.
    const double pulses = j["gl_en_pulses"].get<double>() / 2;
    CHECK(b["gl_en_gate"].get<double>() == Approx(pulses * (63 * 48 + 64 * 47) * 1.5e-15 * 1.8 * 1.8));
    CHECK(b["charge_sharing"].get<double>() > 0);
    double sum = 0;
    for (const auto& kv : b.items()) sum += kv.value().get<double>();
    CHECK(sum == Approx(rows.back().count("energy_j") ? num(rows.back(), "energy_j") : 0).epsilon(1e-12));
}

TEST_CASE("Reset energy equals Vrst times the charge the dumped end planes need", "[energy][cli]")
{
    // Local adaptation (no pulse) and every other coefficient zero: the frame's
    // energy is the reset term alone, Vrst·Σ[C_px(Vrst − Vpx) + C_a(Vrst − Va)].
    const auto dir = scratch_dir("energy-reset");
    write_text(dir / "c.yaml", small_cfg);
    const auto r = run_cli("run --quiet --config " + (dir / "c.yaml").string() + " --out " + (dir / "out").string() +
                           " --set sequencer.t_adj=0.1 --set output.dump_analog=true --set energy.switch_gate_c=0"
                           " --set energy.buffer_load_c=0 --set energy.adc_fom=0 --set energy.readout_per_bit=0"
                           " --set energy.host_link_per_bit=0");
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
    const cv::Mat vpx = cv::imread((dir / "out" / "analog" / "frame_0001_vpx.exr").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat va = cv::imread((dir / "out" / "analog" / "frame_0001_va.exr").string(), cv::IMREAD_UNCHANGED);
    REQUIRE(!vpx.empty());
    REQUIRE(!va.empty());
    const double n = 64 * 48, vrst = 1.5, c = 20e-15;
    const double q = c * (vrst * n - cv::sum(vpx)[0]) + c * (vrst * n - cv::sum(va)[0]);
    const auto rows = read_csv((dir / "out" / "frames.csv").string());
    REQUIRE(q > 0);
    CHECK(num(rows.back(), "energy_j") == Approx(vrst * q).epsilon(1e-6));  // EXR planes are 32-bit floats
    CHECK(summary(dir / "out")["energy_j"]["last_frame_breakdown"]["charge_sharing"].get<double>() == 0.0);
}

// Runs `sehdr run` on the default scenario (builtin room, Vmid 1.0 V, room
// light ×0.1 at frame 20) with overrides, reads frames.csv back.
#pragma once

#include "cli_support.hpp"
#include "csv_reader.hpp"
#include "sc_test_support.hpp"
#include "tuner/policy.hpp"

#include <catch2/catch.hpp>

#include <string>
#include <vector>

namespace sehdr::testing {

inline std::vector<CsvRow> run_frames(const std::string& name, const std::string& extra)
{
    const auto dir = scratch_dir(name);
    const auto r = run_cli("run --quiet --set output.plots=false --set output.png_every=0 --out " +
                           (dir / "out").string() + " " + extra);
    INFO(r.output);
    REQUIRE(r.exit_code == 0);
    return read_csv((dir / "out" / "frames.csv").string());
}

inline double num(const CsvRow& r, const char* k) { return std::stod(r.at(k)); }

inline std::vector<tuner::Observation> observations(const std::vector<CsvRow>& rows)
{
    std::vector<tuner::Observation> obs;
    obs.reserve(rows.size());
    for (const auto& r : rows)
        obs.push_back({std::stoll(r.at("frame")), num(r, "t_adj_s"), std::stoll(r.at("sat_pixels")), num(r, "corr")});
    return obs;
}

}  // namespace sehdr::testing

// An ADC resolution change alone does not change the loop's decisions: the
// default decision grid (tuner.histogram_bins = 0) reads a 10- or 12-bit frame
// on the 8-bit code grid.  The same scene at 8, 10 and 12 bits must give the
// same T_adj sequence; before the grid, the 12-bit loop locked at T_adj = 0.
#include "loop_support.hpp"

using namespace sehdr;
using namespace sehdr::testing;

namespace {

// The default scenario at QVGA, 40 frames (tuning, lock, restart, lock).
const std::string k_args = "--frames 40";

std::vector<double> t_adj_sequence(const std::vector<CsvRow>& rows)
{
    std::vector<double> t;
    t.reserve(rows.size());
    for (const auto& r : rows) t.push_back(num(r, "t_adj_s"));
    return t;
}

void check_bits_independent(const std::string& policy)
{
    const std::string set = k_args + " --set tuner.policy=" + policy + " --set adc.bits=";
    const auto r8 = run_frames("bits8-" + policy, set + "8");
    const auto t8 = t_adj_sequence(r8);
    REQUIRE(t8.size() == 40);
    // The 8-bit loop really tunes (several distinct T_adj values, ends above 0).
    CHECK(t8.back() > 0.0);
    for (int bits : {10, 12}) {
        INFO(bits << " bits");
        const auto rb = run_frames("bits" + std::to_string(bits) + "-" + policy, set + std::to_string(bits));
        CHECK(t_adj_sequence(rb) == t8);
        for (std::size_t i = 0; i < rb.size(); ++i) {
            INFO("frame " << i);
            CHECK(rb[i].at("tuner_event") == r8[i].at("tuner_event"));
            // corr on the 8-bit grid: within the double rounding at level edges
            // (a fraction ~255/2^bits of the pixels moves by one level).
            CHECK(num(rb[i], "corr") == Approx(num(r8[i], "corr")).margin(bits == 10 ? 5e-3 : 2e-3));
        }
    }
    // The old reading (one bin per code) is still there, and does change the
    // 12-bit decisions: the reason for the grid.
    const auto raw = run_frames("bits12raw-" + policy, set + "12 --set tuner.histogram_bins=4096");
    if (policy == "paper") CHECK(t_adj_sequence(raw) != t8);
}

}  // namespace

TEST_CASE("ADC bits: paper policy decides the same at 8, 10 and 12 bits", "[loop][bits]")
{
    check_bits_independent("paper");
}

TEST_CASE("ADC bits: golden policy decides the same at 8, 10 and 12 bits", "[loop][bits]")
{
    check_bits_independent("golden");
}

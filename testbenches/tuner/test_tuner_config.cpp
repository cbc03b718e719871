// Tuner settings: defaults, registry binding, and validation naming the key.
#include "config/param_registry.hpp"
#include "tuner/criterion.hpp"
#include "tuner/policy.hpp"
#include "tuner/tuner_config.hpp"

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>

using namespace sehdr::tuner;
using Catch::Matchers::Contains;
using sehdr::config::ConfigError;

TEST_CASE("TunerConfig defaults are the paper's values and validate", "[tuner][config]")
{
    const TunerConfig c;
    CHECK(c.policy == sehdr::tuner::PolicyKind::paper);
    CHECK(c.delta_t_adj_s == 800e-6);
    CHECK(c.k1 == 1.2);
    CHECK(c.k2 == 0.8);
    CHECK(c.criterion == sehdr::tuner::CriterionKind::corr);
    CHECK(c.histogram_bins == 0);
    CHECK(c.histogram_threads == 0);
    CHECK(c.locked_tracking == sehdr::tuner::LockedTracking::hold);
    CHECK_FALSE(c.cap_stops);
    CHECK(c.sat_compare == sehdr::tuner::Compare::strict);
    CHECK(c.corr_compare == sehdr::tuner::Compare::strict);
    CHECK(c.restart_rule == sehdr::tuner::RestartRule::both);
    CHECK(c.stale_frames == sehdr::tuner::StaleFrames::ignore);
    CHECK(c.t_adj_match_tolerance_s == 1e-6);
    CHECK_NOTHROW(validate_tuner(c));
}

TEST_CASE("validate_tuner: k1 <= 1 names tuner.k1", "[tuner][config]")
{
    for (double k1 : {1.0, 0.5, -2.0, std::nan("")}) {
        TunerConfig c;
        c.k1 = k1;
        CHECK_THROWS_AS(validate_tuner(c), ConfigError);
        CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.k1"));
    }
}

TEST_CASE("validate_tuner: k2 outside (0, 1) names tuner.k2", "[tuner][config]")
{
    for (double k2 : {0.0, 1.0, 1.5, -0.1, std::nan("")}) {
        TunerConfig c;
        c.k2 = k2;
        CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.k2"));
    }
}

TEST_CASE("validate_tuner: non-positive delta_t_adj names tuner.delta_t_adj", "[tuner][config]")
{
    for (double d : {0.0, -800e-6, std::nan(""), static_cast<double>(INFINITY)}) {
        TunerConfig c;
        c.delta_t_adj_s = d;
        CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.delta_t_adj"));
    }
}

TEST_CASE("validate_tuner: bins and tolerance are checked, naming their keys", "[tuner][config]")
{
    TunerConfig c;
    c.histogram_bins = 300;
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.histogram_bins"));
    c.histogram_bins = 1;
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.histogram_bins"));
    c.histogram_bins = 64;
    CHECK_NOTHROW(validate_tuner(c));
    c.t_adj_match_tolerance_s = 400e-6;  // = delta_t_adj / 2: neighbours could be confused
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.t_adj_match_tolerance"));
    c.t_adj_match_tolerance_s = -1e-9;
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.t_adj_match_tolerance"));
}

TEST_CASE("validate_tuner: a variant outside its name table names its key", "[tuner][config]")
{
    // Only a cast can make one (the registry refuses unknown names, below).
    TunerConfig c;
    c.policy = static_cast<PolicyKind>(77);
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.policy") && Contains("golden"));
    c = TunerConfig{};
    c.criterion = static_cast<CriterionKind>(77);
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.criterion"));
    c = TunerConfig{};
    c.locked_tracking = static_cast<LockedTracking>(77);
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.locked_tracking"));
    c = TunerConfig{};
    c.stale_frames = static_cast<StaleFrames>(77);
    CHECK_THROWS_WITH(validate_tuner(c), Contains("tuner.stale_frames"));
}

TEST_CASE("tuner variants: one name table per enum, the registry's choices and the factories' names", "[tuner][config]")
{
    sehdr::config::Registry reg;
    TunerConfig c;
    register_tuner_params(reg, c);
    CHECK(reg.find("tuner.policy")->choices() == name_list<PolicyKind>());
    CHECK(reg.find("tuner.criterion")->choices() == name_list<CriterionKind>());
    CHECK(reg.find("tuner.sat_compare")->choices() == name_list<Compare>());
    for (const auto& [k, n] : names(PolicyKind{})) {
        reg.set("tuner.policy", n, "--set");
        CHECK(c.policy == k);
        CHECK(name(k) == n);
        CHECK(make_policy(c, 100, 0.1, 0.0)->name() == n);
    }
    for (const auto& [k, n] : names(CriterionKind{})) {
        reg.set("tuner.criterion", n, "--set");
        CHECK(c.criterion == k);
        CHECK(make_criterion(k)->name() == n);
    }
    reg.set("tuner.restart_rule", "either", "--set");
    CHECK(c.restart_rule == RestartRule::either);
    CHECK(reg.to_json()["tuner"]["restart_rule"] == "either");
}

TEST_CASE("register_tuner_params: every key has its default, unit and description", "[tuner][config]")
{
    sehdr::config::Registry reg;
    TunerConfig c;
    c.k1 = 99;  // overwritten by the registered default
    register_tuner_params(reg, c);
    CHECK(c.k1 == 1.2);
    for (const char* key :
         {"tuner.policy", "tuner.delta_t_adj", "tuner.k1", "tuner.k2", "tuner.criterion", "tuner.histogram_bins",
          "tuner.histogram_threads", "tuner.locked_tracking", "tuner.cap_stops", "tuner.sat_compare",
          "tuner.corr_compare", "tuner.restart_rule", "tuner.stale_frames", "tuner.t_adj_match_tolerance",
          "tuner.sat_weight", "tuner.min_gain"}) {
        INFO(key);
        const auto* p = reg.find(key);
        REQUIRE(p != nullptr);
        CHECK_FALSE(p->description().empty());
    }
    CHECK(reg.find("tuner.delta_t_adj")->unit_text() == "s");
    CHECK(reg.find("tuner.t_adj_match_tolerance")->unit_text() == "s");
    CHECK(reg.find("tuner.criterion")->choices().size() == 5);
    // The policy list is one list: the registry's choices are tuner_policy_names().
    CHECK(reg.find("tuner.policy")->choices() == tuner_policy_names());
    CHECK(tuner_policy_names() ==
          std::vector<std::string>{"fixed", "paper", "from_previous", "dynamic_step", "golden"});
}

TEST_CASE("register_tuner_params: --set values land in the struct, bad ones name the key", "[tuner][config]")
{
    sehdr::config::Registry reg;
    TunerConfig c;
    register_tuner_params(reg, c);
    reg.set("tuner.k1", "1.5", "--set");
    reg.set("tuner.criterion", "emd", "--set");
    reg.set("tuner.delta_t_adj", "400e-6", "--set");
    reg.set("tuner.cap_stops", "true", "--set");
    CHECK(c.k1 == 1.5);
    CHECK(c.criterion == sehdr::tuner::CriterionKind::emd);
    CHECK(c.delta_t_adj_s == 400e-6);
    CHECK(c.cap_stops);
    CHECK_THROWS_WITH(reg.set("tuner.k1", "0.9", "--set"), Contains("tuner.k1"));
    CHECK_THROWS_WITH(reg.set("tuner.k2", "1", "--set"), Contains("tuner.k2"));
    CHECK_THROWS_WITH(reg.set("tuner.delta_t_adj", "0", "--set"), Contains("tuner.delta_t_adj"));
    CHECK_THROWS_WITH(reg.set("tuner.policy", "gradient", "--set"), Contains("tuner.policy"));
    CHECK_THROWS_WITH(reg.set("tuner.criterion", "chisq", "--set"), Contains("tuner.criterion"));
}

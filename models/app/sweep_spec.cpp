#include "app/sweep_spec.hpp"

#include "app/full_config.hpp"
#include "app/sweep_variants.hpp"
#include "config/name_table.hpp"
#include "config/param_registry.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <new>
#include <optional>
#include <random>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using sehdr::config::ConfigError;
using sehdr::config::Param;

namespace sehdr::app {

const Assignments& lean_output_defaults()
{
    // A sweep point writes frames.csv and summary.json only, unless the spec's
    // `set` asks for more (PNGs, plots, a VCD).
    static const Assignments lean = {{"output.png_every", "0"}, {"output.plots", "false"}, {"output.vcd", ""}};
    return lean;
}

namespace {

std::string trim(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

// Why `text` is not a value of `p`'s type (empty optional: it is).  Range and
// cross-key checks are the point's business, not the spec's.
std::optional<std::string> type_error(const Param& p, const std::string& text)
{
    const std::string t = trim(text);
    char* end = nullptr;
    errno = 0;
    switch (p.kind()) {
    case Param::Kind::real: {
        const double v = std::strtod(t.c_str(), &end);
        if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v))
            return fmt::format("expected a finite number{}", p.unit_text().empty() ? "" : " in " + p.unit_text());
        return std::nullopt;
    }
    case Param::Kind::integer: {
        if (!t.empty() && t[0] != '-') {
            std::strtoull(t.c_str(), &end, 10);
        } else {
            std::strtoll(t.c_str(), &end, 10);
        }
        if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE) return std::string("expected an integer");
        return std::nullopt;
    }
    case Param::Kind::boolean: {
        static const std::set<std::string> ok = {"true", "True", "on", "yes", "1", "false", "False", "off", "no", "0"};
        if (!ok.count(t)) return std::string("expected true or false");
        return std::nullopt;
    }
    case Param::Kind::choice: {
        const auto& c = p.choices();
        if (std::find(c.begin(), c.end(), t) == c.end()) return fmt::format("expected one of: {}", p.range_text());
        return std::nullopt;
    }
    case Param::Kind::text: return std::nullopt;
    case Param::Kind::node: {
        try {
            YAML::Load(text);
        } catch (const YAML::Exception& e) {
            return "malformed YAML value: " + e.msg;
        }
        return std::nullopt;
    }
    }
    return std::nullopt;
}

// Spec parsing context: one registry (for key look-ups and their messages),
// the spec's name for origins.
struct Ctx {
    config::Registry reg;
    FullConfig cfg;
    std::string file;  // spec file name as the user gave it

    Ctx() { register_all(reg, cfg); }

    [[noreturn]] void fail(const std::string& where, const std::string& what) const
    {
        throw ConfigError(fmt::format("{}: {}: {}", file, where, what));
    }

    const Param& param(const std::string& key, const std::string& where)
    {
        const Param* p = reg.find(key);
        if (!p) {
            try {
                reg.set(key, "0", fmt::format("{}: {}", file, where));  // the registry's message, with its suggestion
            } catch (const ConfigError&) {
                throw;
            }
            fail(where, "unknown key '" + key + "'");
        }
        return *p;
    }

    void check_value(const Param& p, const std::string& text, const std::string& where) const
    {
        if (auto e = type_error(p, text)) fail(where, fmt::format("{}: {}, got '{}'", p.key(), *e, text));
    }

    std::string scalar(const YAML::Node& n, const std::string& where) const
    {
        if (!n.IsScalar()) fail(where, "expected a single value (number, word or quoted text)");
        return n.Scalar();
    }

    // true or false (yaml-cpp's as<bool>(fallback) would take "maybe" as false).
    bool flag(const YAML::Node& n, const std::string& where) const
    {
        bool b = false;
        if (!n.IsScalar() || !YAML::convert<bool>::decode(n, b))
            fail(where, fmt::format("expected true or false, got '{}'", n.IsScalar() ? n.Scalar() : "a list or map"));
        return b;
    }

    double number(const YAML::Node& n, const std::string& where) const
    {
        const std::string t = trim(scalar(n, where));
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(t.c_str(), &end);
        if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE || !std::isfinite(v))
            fail(where, fmt::format("expected a finite number, got '{}'", t));
        return v;
    }
};

// Every map of the spec: plain keys, each once (yaml-cpp would keep the last of
// two equal keys, silently).  Names the key path and both lines.
void check_keys(const Ctx& c, const YAML::Node& n, const std::string& path)
{
    if (n.IsSequence()) {
        for (std::size_t i = 0; i < n.size(); ++i) check_keys(c, n[i], fmt::format("{}[{}]", path, i));
        return;
    }
    if (!n.IsMap()) return;
    std::map<std::string, int> seen;  // key -> line
    for (const auto& kv : n) {
        const std::string where = path.empty() ? "top level" : path;
        if (!kv.first.IsScalar())
            c.fail(fmt::format("{} (line {})", where, kv.first.Mark().line + 1), "keys must be plain names");
        const std::string k = kv.first.Scalar();
        const std::string full = path.empty() ? k : path + "." + k;
        const int line = kv.first.Mark().line + 1;
        if (const auto it = seen.find(k); it != seen.end())
            c.fail(fmt::format("{} (line {})", full, line),
                   fmt::format("duplicate key (first given on line {})", it->second));
        seen.emplace(k, line);
        check_keys(c, kv.second, full);
    }
}

std::string show_number(double v, const Param& p)
{
    if (p.kind() == Param::Kind::integer) return fmt::format("{}", std::llround(v));
    // 12 significant digits: 0.0008 * 3 is 0.0024, not 0.0024000000000000002.
    return fmt::format("{:.12g}", v);
}

void check_integral(Ctx& c, const Param& p, double v, const std::string& where)
{
    if (p.kind() == Param::Kind::integer && std::fabs(v - std::round(v)) > 1e-9 * std::max(1.0, std::fabs(v)))
        c.fail(where, fmt::format("{} is an integer key; the range gives {}", p.key(), v));
}

// grid value list: a YAML list, or a range map {from, to, step} / {from, to, num[, log]}.
std::vector<std::string> value_list(Ctx& c, const Param& p, const YAML::Node& n, const std::string& where)
{
    std::vector<std::string> out;
    if (p.kind() == Param::Kind::node)
        c.fail(where, p.key() + " takes a YAML structure and cannot be swept; put it in `set` or the base config");
    if (n.IsSequence()) {
        for (std::size_t i = 0; i < n.size(); ++i) {
            const std::string w = fmt::format("{}[{}]", where, i);
            std::string t = c.scalar(n[i], w);
            c.check_value(p, t, w);
            out.push_back(t);
        }
    } else if (n.IsMap()) {
        for (const auto& kv : n) {
            const std::string k = kv.first.as<std::string>();
            if (k != "from" && k != "to" && k != "step" && k != "num" && k != "log")
                c.fail(where, fmt::format("unknown range field '{}' (from, to, and step or num, optional log)", k));
        }
        if (p.kind() != Param::Kind::real && p.kind() != Param::Kind::integer)
            c.fail(where, fmt::format("a range needs a numeric key; {} is not", p.key()));
        if (!n["from"] || !n["to"]) c.fail(where, "a range needs `from` and `to`");
        const double from = c.number(n["from"], where + ".from"), to = c.number(n["to"], where + ".to");
        const bool log = n["log"] ? c.flag(n["log"], where + ".log") : false;
        if (n["step"] && n["num"]) c.fail(where, "give `step` or `num`, not both");
        if (n["step"]) {
            if (log) c.fail(where, "`log` goes with `num`, not `step`");
            const double step = c.number(n["step"], where + ".step");
            if (step <= 0) c.fail(where + ".step", "must be > 0");
            if (to < from) c.fail(where, "`to` is below `from`");
            const double count = std::floor((to - from) / step * (1 + 1e-12) + 1e-9);
            if (count > 1e6) c.fail(where, "more than a million values");
            for (long i = 0; i <= long(count); ++i) {
                const double v = from + double(i) * step;
                check_integral(c, p, v, where);
                out.push_back(show_number(v, p));
            }
        } else if (n["num"]) {
            const double num = c.number(n["num"], where + ".num");
            if (num < 1 || num > 1e6 || num != std::floor(num))
                c.fail(where + ".num", "must be a whole number from 1 to 1e6");
            if (log && (from <= 0 || to <= 0)) c.fail(where, "a log range needs from > 0 and to > 0");
            for (long i = 0; i < long(num); ++i) {
                const double f = num == 1 ? 0.0 : double(i) / (num - 1);
                const double v =
                    log ? std::exp(std::log(from) + f * (std::log(to) - std::log(from))) : from + f * (to - from);
                const double vv = (i == long(num) - 1 && num > 1) ? to : v;  // exact end point
                check_integral(c, p, std::round(vv * 1e9) / 1e9 == std::round(vv) ? std::round(vv) : vv, where);
                out.push_back(show_number(vv, p));
            }
        } else
            c.fail(where, "a range needs `step` or `num`");
        for (const auto& t : out) c.check_value(p, t, where);
    } else
        c.fail(where, "expected a list of values or a range {from, to, step | num, log}");
    if (out.empty()) c.fail(where, "no values");
    return out;
}

// Flattens `set` (dotted keys or nested maps) down to registered keys.
void flatten_set(Ctx& c, const YAML::Node& n, const std::string& prefix, Assignments& out)
{
    for (const auto& kv : n) {
        const std::string k = prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>();
        const std::string where = "set." + k;
        const Param* p = c.reg.find(k);
        if (!p && kv.second.IsMap()) {
            flatten_set(c, kv.second, k, out);
            continue;
        }
        const Param& pp = c.param(k, where);
        std::string text;
        if (pp.kind() == Param::Kind::node) {
            YAML::Emitter e;
            e.SetMapFormat(YAML::Flow);
            e.SetSeqFormat(YAML::Flow);
            e << kv.second;
            text = e.c_str();
        } else
            text = c.scalar(kv.second, where);
        c.check_value(pp, text, where);
        out.emplace_back(k, text);
    }
}

std::uint64_t fnv1a(const std::string& s)
{
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char ch : s) {
        h ^= ch;
        h *= 1099511628211ull;
    }
    return h;
}

// Uniform in [0, 1) from the top 53 bits: the same on every platform
// (std::uniform_real_distribution is not).
double unit_uniform(std::mt19937_64& g) { return double(g() >> 11) * 0x1.0p-53; }

struct RandomKey {
    const Param* p;
    double from, to;
    bool log;
};

}  // namespace

SweepSpec load_sweep_spec(const fs::path& spec_file)
{
    // The rules of --config: bounded read, no directory, no NUL bytes.
    std::string text;
    try {
        text = config::Registry::read_config_text(spec_file.string());
    } catch (const ConfigError& e) {
        throw ConfigError(std::string("--spec ") + e.what());
    }
    return parse_sweep_spec(text, spec_file);
}

SweepSpec parse_sweep_spec(const std::string& text, const fs::path& spec_file)
{
    Ctx c;
    c.file = spec_file.string();
    SweepSpec s;
    s.spec_file = fs::absolute(spec_file);
    const fs::path dir = s.spec_file.parent_path();

    config::Registry::check_single_document(text, c.file);
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const std::bad_alloc&) {
        throw ConfigError(fmt::format("{}: malformed YAML (the parser ran out of memory)", c.file));
    } catch (const YAML::Exception& e) {
        throw ConfigError(fmt::format("{}:{}: malformed YAML: {}", c.file, e.mark.line + 1, e.msg));
    }
    check_keys(c, root, "");
    if (!root.IsMap()) c.fail("top level", "expected a map with base, set, grid, zip, random, objectives, timeout");
    for (const auto& kv : root) {
        const std::string k = kv.first.as<std::string>();
        static const std::set<std::string> known = {"base", "set", "grid", "zip", "random", "objectives", "timeout"};
        if (!known.count(k))
            c.fail(k, "unknown spec section (expected base, set, grid, zip, random, objectives, timeout)");
    }
    nlohmann::json echo = nlohmann::json::object();

    if (root["base"]) {
        const fs::path b = c.scalar(root["base"], "base");
        s.base = fs::absolute(b.is_absolute() ? b : dir / b).lexically_normal();
        try {
            s.base_text = config::Registry::read_config_text(s.base.string());
        } catch (const ConfigError& e) {
            c.fail("base", fmt::format("the run configuration: {}", e.what()));
        }
        // The base must be a valid run configuration on its own (values checked too).
        try {
            config::Registry r;
            FullConfig fc;
            register_all(r, fc);
            r.load_yaml_text(s.base_text, s.base.string());
        } catch (const ConfigError& e) {
            c.fail("base", e.what());
        }
        echo["base"] = s.base.string();
    }

    s.set = lean_output_defaults();
    std::set<std::string> user_set;
    if (root["set"]) {
        if (!root["set"].IsMap()) c.fail("set", "expected a map of KEY: VALUE");
        Assignments user;
        flatten_set(c, root["set"], "", user);
        for (const auto& [k, v] : user) {
            // scene files named in the spec are relative to the spec file
            std::string val = v;
            if (k == "scene.file" && val.rfind("builtin:", 0) != 0 && !val.empty() && fs::path(val).is_relative())
                val = (dir / val).lexically_normal().string();
            s.set.emplace_back(k, val);
            user_set.insert(k);
            echo["set"][k] = v;
        }
    }

    std::set<std::string> swept_set;
    auto add_swept = [&](const std::string& key, const std::string& where) {
        if (!swept_set.insert(key).second) c.fail(where, fmt::format("{} is swept twice", key));
        if (user_set.count(key)) c.fail(where, fmt::format("{} is both in `set` and swept", key));
        s.swept_keys.push_back(key);
    };

    // Each dimension: a list of rows (one value per key of the dimension).
    struct Dim {
        std::vector<std::string> keys;
        std::vector<std::vector<std::string>> rows;
    };
    std::vector<Dim> dims;

    if (root["grid"]) {
        if (!root["grid"].IsMap()) c.fail("grid", "expected a map of KEY: values");
        for (const auto& kv : root["grid"]) {
            const std::string k = kv.first.as<std::string>();
            const std::string where = "grid." + k;
            const Param& p = c.param(k, where);
            add_swept(k, where);
            s.grid_keys.push_back(k);
            auto vals = value_list(c, p, kv.second, where);
            echo["grid"][k] = vals;
            Dim d;
            d.keys = {k};
            for (auto& v : vals) d.rows.push_back({v});
            dims.push_back(std::move(d));
        }
    }
    if (root["zip"]) {
        if (!root["zip"].IsMap()) c.fail("zip", "expected a map of KEY: [values], all lists of one length");
        Dim d;
        std::size_t len = 0;
        for (const auto& kv : root["zip"]) {
            const std::string k = kv.first.as<std::string>();
            const std::string where = "zip." + k;
            const Param& p = c.param(k, where);
            add_swept(k, where);
            auto vals = value_list(c, p, kv.second, where);
            if (!d.keys.empty() && vals.size() != len)
                c.fail(where, fmt::format("{} values where the other zip keys have {}", vals.size(), len));
            len = vals.size();
            echo["zip"][k] = vals;
            d.keys.push_back(k);
            d.rows.resize(len);
            for (std::size_t i = 0; i < len; ++i) d.rows[i].push_back(vals[i]);
        }
        if (!d.keys.empty()) dims.push_back(std::move(d));
    }
    if (root["random"]) {
        const YAML::Node r = root["random"];
        if (!r.IsMap()) c.fail("random", "expected {n, seed, method, keys}");
        for (const auto& kv : r) {
            const std::string k = kv.first.as<std::string>();
            if (k != "n" && k != "seed" && k != "method" && k != "keys")
                c.fail("random." + k, "unknown field (expected n, seed, method, keys)");
        }
        if (!r["n"] || !r["keys"]) c.fail("random", "needs `n` and `keys`");
        const double n = c.number(r["n"], "random.n");
        if (n < 1 || n > 1e6 || n != std::floor(n)) c.fail("random.n", "must be a whole number from 1 to 1e6");
        std::uint64_t seed = 1;
        if (r["seed"]) {
            const std::string t = trim(c.scalar(r["seed"], "random.seed"));
            char* end = nullptr;
            seed = std::strtoull(t.c_str(), &end, 10);
            if (t.empty() || t[0] == '-' || end != t.c_str() + t.size())
                c.fail("random.seed", "expected a non-negative integer");
        }
        RandomMethod method = RandomMethod::uniform;
        if (r["method"] && !config::from_name(c.scalar(r["method"], "random.method"), method))
            c.fail("random.method", "expected uniform or lhs (Latin hypercube)");
        if (!r["keys"].IsMap()) c.fail("random.keys", "expected a map KEY: {from, to[, log]}");
        std::vector<RandomKey> rk;
        Dim d;
        for (const auto& kv : r["keys"]) {
            const std::string k = kv.first.as<std::string>();
            const std::string where = "random.keys." + k;
            const Param& p = c.param(k, where);
            if (p.kind() != Param::Kind::real && p.kind() != Param::Kind::integer)
                c.fail(where, fmt::format("{} is not numeric; sample it with grid or zip", k));
            add_swept(k, where);
            const YAML::Node kn = kv.second;
            if (!kn.IsMap() || !kn["from"] || !kn["to"]) c.fail(where, "expected {from, to[, log]}");
            for (const auto& f : kn) {
                const std::string fk = f.first.as<std::string>();
                if (fk != "from" && fk != "to" && fk != "log")
                    c.fail(where, fmt::format("unknown field '{}' (from, to, log)", fk));
            }
            RandomKey x{&p, c.number(kn["from"], where + ".from"), c.number(kn["to"], where + ".to"),
                        kn["log"] ? c.flag(kn["log"], where + ".log") : false};
            if (x.to < x.from) c.fail(where, "`to` is below `from`");
            if (x.log && x.from <= 0) c.fail(where, "a log range needs from > 0");
            rk.push_back(x);
            d.keys.push_back(k);
        }
        std::mt19937_64 g(seed);
        const std::size_t N = std::size_t(n);
        std::vector<std::vector<double>> u(rk.size(), std::vector<double>(N));
        for (std::size_t j = 0; j < rk.size(); ++j) {
            if (method == RandomMethod::lhs) {
                // One sample per stratum of width 1/N, strata shuffled per key.
                std::vector<std::size_t> perm(N);
                for (std::size_t i = 0; i < N; ++i) perm[i] = i;
                for (std::size_t i = N; i > 1; --i) std::swap(perm[i - 1], perm[g() % i]);
                for (std::size_t i = 0; i < N; ++i) u[j][i] = (double(perm[i]) + unit_uniform(g)) / double(N);
            } else
                for (std::size_t i = 0; i < N; ++i) u[j][i] = unit_uniform(g);
        }
        d.rows.resize(N);
        for (std::size_t i = 0; i < N; ++i)
            for (std::size_t j = 0; j < rk.size(); ++j) {
                const auto& x = rk[j];
                double v = x.log ? std::exp(std::log(x.from) + u[j][i] * (std::log(x.to) - std::log(x.from)))
                                 : x.from + u[j][i] * (x.to - x.from);
                if (x.p->kind() == Param::Kind::integer) v = std::round(v);
                d.rows[i].push_back(show_number(v, *x.p));
            }
        echo["random"] = {{"n", N}, {"seed", seed}, {"method", config::name(method)}};
        for (const auto& x : rk) echo["random"]["keys"][x.p->key()] = {{"from", x.from}, {"to", x.to}, {"log", x.log}};
        if (!d.keys.empty()) dims.push_back(std::move(d));
    }

    if (root["objectives"]) {
        const YAML::Node o = root["objectives"];
        if (!o.IsMap() || o.size() != 2)
            c.fail("objectives",
                   "expected two metrics with their direction, e.g. {corr_last: max, sat_pixels_last: min}");
        for (const auto& kv : o) {
            const std::string m = kv.first.as<std::string>();
            const std::string dirn = c.scalar(kv.second, "objectives." + m);
            if (dirn != "max" && dirn != "min") c.fail("objectives." + m, "expected max or min");
            s.objectives.push_back({m, dirn == "max"});
            echo["objectives"][m] = dirn;
        }
    }
    if (root["timeout"]) {
        s.timeout_s = c.number(root["timeout"], "timeout");
        if (s.timeout_s <= 0) c.fail("timeout", "must be > 0 s");
        echo["timeout_s"] = s.timeout_s;
    }

    // Cartesian product of the dimensions, the last one fastest.
    std::size_t total = 1;
    for (const auto& d : dims) {
        total *= d.rows.size();
        if (total > 1000000) c.fail("grid", "more than a million points");
    }
    std::vector<std::size_t> idx(dims.size(), 0);
    const int width = std::max<int>(4, int(std::to_string(total > 0 ? total - 1 : 0).size()));
    for (std::size_t n = 0; n < total; ++n) {
        SweepPoint pt;
        pt.index = int(n);
        pt.id = fmt::format("{:0{}d}", n, width);
        for (std::size_t d = 0; d < dims.size(); ++d)
            for (std::size_t k = 0; k < dims[d].keys.size(); ++k) {
                std::string v = dims[d].rows[idx[d]][k];
                if (dims[d].keys[k] == "scene.file" && v.rfind("builtin:", 0) != 0 && !v.empty() &&
                    fs::path(v).is_relative())
                    v = (dir / v).lexically_normal().string();
                pt.swept.emplace_back(dims[d].keys[k], v);
            }
        s.points.push_back(std::move(pt));
        for (std::size_t d = dims.size(); d-- > 0;) {
            if (++idx[d] < dims[d].rows.size()) break;
            idx[d] = 0;
        }
    }
    echo["points"] = s.points.size();
    s.echo = echo;

    // Identity: what decides the points' results (not the timeout, not the paths of DIR).
    nlohmann::json id = {{"base_text", s.base_text}, {"set", s.set}};
    for (const auto& p : s.points) id["points"].push_back(p.swept);
    s.identity = fmt::format("{:016x}", fnv1a(id.dump()));
    return s;
}

}  // namespace sehdr::app

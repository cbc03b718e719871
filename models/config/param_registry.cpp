#include "config/param_registry.hpp"

#include <cctype>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <sstream>
#include <system_error>
#include <type_traits>
#include <utility>

namespace sehdr::config {

namespace {

std::string trim(const std::string& s)
{
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}

// Shortest round-trip text of a double, so the echo reproduces the run.
std::string show_real(double v) { return fmt::format("{}", v); }

// A range bound for people: exact, and in scientific notation where that is
// shorter and the plain text is long (1e12, not 1000000000000).
std::string show_bound(double v)
{
    std::string plain = show_real(v);
    for (int digits = 0; digits <= 17; ++digits) {
        std::string sci = fmt::format("{:.{}e}", v, digits);
        if (std::strtod(sci.c_str(), nullptr) != v) continue;
        // "1.5e+09" -> "1.5e9", "1e-05" -> "1e-5"
        const auto e = sci.find('e');
        std::string mant = sci.substr(0, e), ex = sci.substr(e + 1);
        const bool neg = ex[0] == '-';
        ex = ex.substr(1);
        ex.erase(0, std::min(ex.find_first_not_of('0'), ex.size() - 1));
        sci = mant + "e" + (neg ? "-" : "") + ex;
        return plain.size() > 7 && sci.size() < plain.size() ? sci : plain;
    }
    return plain;
}

double parse_real(const std::string& key, const std::string& text, const std::string& origin, const std::string& unit)
{
    const std::string t = trim(text);
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE)
        throw ConfigError(fmt::format("{}: {}: expected a number{}, got '{}'{}", origin, key,
                                      unit.empty() ? "" : " in " + unit, text,
                                      errno == ERANGE ? " (beyond the range of a double)" : " (not a number)"));
    if (!std::isfinite(v)) throw ConfigError(fmt::format("{}: {}: value must be finite, got '{}'", origin, key, text));
    return v;
}

std::int64_t parse_int(const std::string& key, const std::string& text, const std::string& origin)
{
    const std::string t = trim(text);
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (t.empty() || end != t.c_str() + t.size() || errno == ERANGE)
        throw ConfigError(fmt::format("{}: {}: expected an integer, got '{}'{}", origin, key, text,
                                      errno == ERANGE ? " (beyond 64 bits)" : " (not a whole number)"));
    return v;
}

std::size_t edit_distance(const std::string& a, const std::string& b)
{
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string where(const std::string& file, const YAML::Node& n)
{
    const auto m = n.Mark();
    if (m.is_null()) return file;
    return fmt::format("{}:{}", file, m.line + 1);
}

}  // namespace

Param::Param(std::string key, Kind kind) : key_(std::move(key)), kind_(kind) {}

Param& Param::unit(std::string u)
{
    unit_ = std::move(u);
    return *this;
}
Param& Param::describe(std::string d)
{
    desc_ = std::move(d);
    return *this;
}
Param& Param::range(double lo, double hi)
{
    lo_ = lo;
    hi_ = hi;
    return *this;
}
Param& Param::open_below()
{
    lo_open_ = true;
    return *this;
}
Param& Param::open_above()
{
    hi_open_ = true;
    return *this;
}
Param& Param::allow_infinite()
{
    allow_inf_ = true;
    return *this;
}

std::string Param::value_text() const { return show_ ? show_() : std::string{}; }

std::string Param::range_text() const
{
    if (kind_ == Kind::choice) {
        std::string s;
        for (const auto& c : choices_) s += (s.empty() ? "" : " | ") + c;
        return s;
    }
    if (kind_ != Kind::real && kind_ != Kind::integer) return {};
    const bool has_lo = std::isfinite(lo_), has_hi = std::isfinite(hi_);
    if (!has_lo && !has_hi) return {};
    return fmt::format("{}{}, {}{}", lo_open_ ? "(" : "[", has_lo ? show_bound(lo_) : "-inf",
                       has_hi ? show_bound(hi_) : "inf", hi_open_ ? ")" : "]");
}

void Param::check_range(double v, const std::string& text, const std::string& origin) const
{
    const bool below = lo_open_ ? !(v > lo_) : !(v >= lo_);
    const bool above = hi_open_ ? !(v < hi_) : !(v <= hi_);
    if (below || above)
        throw ConfigError(fmt::format("{}: {} = {}{} is out of range {}", origin, key_, text,
                                      unit_.empty() ? "" : " " + unit_, range_text()));
}

void Param::set_text(const std::string& text, const std::string& origin)
{
    if (kind_ == Kind::node)
        throw ConfigError(fmt::format("{}: {} takes a YAML list or map; give it in the config file", origin, key_));
    parse_(text, origin);
    set_ = true;
    if (on_set_) on_set_();
}

Param& Param::on_set(std::function<void()> f)
{
    on_set_ = std::move(f);
    return *this;
}

void Param::set_node(const YAML::Node& node, const std::string& origin)
{
    if (kind_ == Kind::node) {
        // The owner converts the subtree; a yaml-cpp conversion error inside it
        // (a map where a number belongs, ...) must still name file, line and key.
        try {
            take_node_(node, origin);
            if (on_set_) on_set_();
        } catch (const YAML::Exception& e) {
            const auto m = e.mark;
            throw ConfigError(fmt::format(
                "{}: {}: wrong type inside the value{}: {}", origin, key_,
                m.is_null() ? std::string() : fmt::format(" (line {}, column {})", m.line + 1, m.column + 1), e.msg));
        }
        set_ = true;
        return;
    }
    if (!node.IsScalar())
        throw ConfigError(fmt::format("{}: {}: expected a single value{}, got a {}", origin, key_,
                                      unit_.empty() ? "" : " in " + unit_,
                                      node.IsSequence() ? "list"
                                      : node.IsMap()    ? "map"
                                                        : "null"));
    set_text(node.Scalar(), origin);
}

Registry::Registry() = default;
Registry::~Registry() = default;

Param& Registry::add(std::unique_ptr<Param> p)
{
    if (find(p->key())) throw std::logic_error("parameter registered twice: " + p->key());
    params_.push_back(std::move(p));
    return *params_.back();
}

Param& Registry::add_real(const std::string& key, double* target, double def)
{
    auto p = std::make_unique<Param>(key, Param::Kind::real);
    Param* raw = p.get();
    *target = def;
    p->default_ = show_real(def);
    p->parse_ = [raw, target](const std::string& text, const std::string& origin) {
        std::string t = trim(text);
        for (auto& ch : t) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        const bool inf = raw->allow_inf_ && (t == "inf" || t == "+inf" || t == ".inf" || t == "+.inf" ||
                                             t == "infinity" || t == "+infinity");
        const double v =
            inf ? std::numeric_limits<double>::infinity() : parse_real(raw->key(), text, origin, raw->unit_text());
        raw->check_range(v, trim(text), origin);
        *target = v;
    };
    p->show_ = [target] { return show_real(*target); };
    return add(std::move(p));
}

Param& Registry::add_int(const std::string& key, std::int64_t* target, std::int64_t def)
{
    auto p = std::make_unique<Param>(key, Param::Kind::integer);
    Param* raw = p.get();
    *target = def;
    p->default_ = std::to_string(def);
    p->parse_ = [raw, target](const std::string& text, const std::string& origin) {
        const auto v = parse_int(raw->key(), text, origin);
        raw->check_range(static_cast<double>(v), trim(text), origin);
        *target = v;
    };
    p->show_ = [target] { return std::to_string(*target); };
    return add(std::move(p));
}

Param& Registry::add_int(const std::string& key, int* target, int def)
{
    auto p = std::make_unique<Param>(key, Param::Kind::integer);
    Param* raw = p.get();
    *target = def;
    p->default_ = std::to_string(def);
    p->lo_ = -2147483648.0;
    p->hi_ = 2147483647.0;
    p->parse_ = [raw, target](const std::string& text, const std::string& origin) {
        const auto v = parse_int(raw->key(), text, origin);
        raw->check_range(static_cast<double>(v), trim(text), origin);
        *target = static_cast<int>(v);
    };
    p->show_ = [target] { return std::to_string(*target); };
    return add(std::move(p));
}

Param& Registry::add_seed(const std::string& key, std::uint64_t* target, std::uint64_t def)
{
    auto p = std::make_unique<Param>(key, Param::Kind::integer);
    Param* raw = p.get();
    *target = def;
    p->default_ = std::to_string(def);
    p->parse_ = [raw, target](const std::string& text, const std::string& origin) {
        const std::string t = trim(text);
        char* end = nullptr;
        errno = 0;
        const unsigned long long v = std::strtoull(t.c_str(), &end, 10);
        if (t.empty() || t[0] == '-' || end != t.c_str() + t.size() || errno == ERANGE)
            throw ConfigError(
                fmt::format("{}: {}: expected a non-negative integer seed, got '{}'", origin, raw->key(), text));
        *target = v;
    };
    p->show_ = [target] { return std::to_string(*target); };
    return add(std::move(p));
}

Param& Registry::add_bool(const std::string& key, bool* target, bool def)
{
    auto p = std::make_unique<Param>(key, Param::Kind::boolean);
    Param* raw = p.get();
    *target = def;
    p->default_ = def ? "true" : "false";
    p->parse_ = [raw, target](const std::string& text, const std::string& origin) {
        const std::string t = trim(text);
        if (t == "true" || t == "True" || t == "on" || t == "yes" || t == "1")
            *target = true;
        else if (t == "false" || t == "False" || t == "off" || t == "no" || t == "0")
            *target = false;
        else
            throw ConfigError(fmt::format("{}: {}: expected true or false, got '{}'", origin, raw->key(), text));
    };
    p->show_ = [target] { return std::string(*target ? "true" : "false"); };
    return add(std::move(p));
}

Param& Registry::add_text(const std::string& key, std::string* target, std::string def)
{
    auto p = std::make_unique<Param>(key, Param::Kind::text);
    *target = def;
    p->default_ = std::move(def);
    p->parse_ = [target](const std::string& text, const std::string&) { *target = text; };
    p->show_ = [target] { return *target; };
    return add(std::move(p));
}

Param& Registry::add_choice(const std::string& key, std::string* target, std::string def,
                            std::vector<std::string> choices)
{
    auto p = std::make_unique<Param>(key, Param::Kind::choice);
    Param* raw = p.get();
    *target = def;
    p->default_ = std::move(def);
    p->choices_ = std::move(choices);
    p->parse_ = [raw, target](const std::string& text, const std::string& origin) {
        const std::string t = trim(text);
        const auto& c = raw->choices();
        if (std::find(c.begin(), c.end(), t) == c.end())
            throw ConfigError(fmt::format("{}: {}: unknown value '{}' (expected one of: {})", origin, raw->key(), text,
                                          raw->range_text()));
        *target = t;
    };
    p->show_ = [target] { return *target; };
    return add(std::move(p));
}

Param& Registry::add_choice_fn(const std::string& key, std::string def, std::vector<std::string> choices,
                               std::function<void(const std::string&)> store, std::function<std::string()> show)
{
    auto p = std::make_unique<Param>(key, Param::Kind::choice);
    Param* raw = p.get();
    p->default_ = std::move(def);
    p->choices_ = std::move(choices);
    p->parse_ = [raw, store = std::move(store)](const std::string& text, const std::string& origin) {
        const std::string t = trim(text);
        const auto& c = raw->choices();
        if (std::find(c.begin(), c.end(), t) == c.end())
            throw ConfigError(fmt::format("{}: {}: unknown value '{}' (expected one of: {})", origin, raw->key(), text,
                                          raw->range_text()));
        store(t);
    };
    p->show_ = std::move(show);
    return add(std::move(p));
}

Param& Registry::add_node(const std::string& key, std::function<void(const YAML::Node&, const std::string&)> take,
                          std::function<std::string()> show)
{
    auto p = std::make_unique<Param>(key, Param::Kind::node);
    p->default_ = show ? show() : std::string{};
    p->take_node_ = std::move(take);
    p->show_ = std::move(show);
    return add(std::move(p));
}

const Param* Registry::find(const std::string& key) const
{
    for (const auto& p : params_)
        if (p->key() == key) return p.get();
    return nullptr;
}

Param* Registry::find_mut(const std::string& key)
{
    return const_cast<Param*>(static_cast<const Registry*>(this)->find(key));
}

bool Registry::was_set(const std::string& key) const
{
    const Param* p = find(key);
    return p && p->was_set();
}

std::string Registry::suggest(const std::string& key) const
{
    std::string best;
    std::size_t best_d = std::string::npos;
    for (const auto& p : params_) {
        const auto d = edit_distance(key, p->key());
        if (d < best_d) {
            best_d = d;
            best = p->key();
        }
    }
    // Also match on the last component alone ("v_mid" for "pixel.v_mid").
    if (best_d > 3) {
        const auto leaf = key.substr(key.rfind('.') + 1);
        for (const auto& p : params_)
            if (p->key().substr(p->key().rfind('.') + 1) == leaf) return "; did you mean '" + p->key() + "'?";
        return "; run 'sehdr params' for the list of keys";
    }
    return "; did you mean '" + best + "'?";
}

void Registry::set(const std::string& key, const std::string& value, const std::string& origin)
{
    Param* p = find_mut(key);
    if (!p) throw ConfigError(fmt::format("{}: unknown key '{}'{}", origin, key, suggest(key)));
    if (p->kind() == Param::Kind::node) {
        YAML::Node n;
        try {
            n = YAML::Load(value);
        } catch (const YAML::Exception& e) {
            throw ConfigError(fmt::format("{}: {}: malformed YAML value: {}", origin, key, e.msg));
        }
        p->set_node(n, origin);
        return;
    }
    p->set_text(value, origin);
}

void Registry::set_assignment(const std::string& kv)
{
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw ConfigError(fmt::format("--set '{}': expected KEY=VALUE", kv));
    set(trim(kv.substr(0, eq)), kv.substr(eq + 1), "--set " + trim(kv.substr(0, eq)));
}

void Registry::walk(const YAML::Node& node, const std::string& prefix, const std::string& file)
{
    std::vector<std::pair<std::string, std::string>> seen;  // key, where
    for (const auto& kv : node) {
        if (!kv.first.IsScalar()) throw ConfigError(fmt::format("{}: keys must be plain names", where(file, kv.first)));
        const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
        const std::string origin = where(file, kv.first);
        // yaml-cpp keeps the last of two equal keys; a silent override is a mistake.
        for (const auto& [k, at] : seen)
            if (k == key) throw ConfigError(fmt::format("{}: duplicate key '{}' (first given at {})", origin, key, at));
        seen.emplace_back(key, origin);
        if (Param* p = find_mut(key)) {
            p->set_node(kv.second, origin);
            continue;
        }
        // A section: descend if some registered key lives below it.
        const std::string sect = key + ".";
        const bool is_section = std::any_of(params_.begin(), params_.end(),
                                            [&](const auto& p) { return p->key().compare(0, sect.size(), sect) == 0; });
        if (is_section) {
            if (!kv.second.IsMap())
                throw ConfigError(fmt::format("{}: '{}' is a section: expected a map of keys below it", origin, key));
            walk(kv.second, key, file);
            continue;
        }
        throw ConfigError(fmt::format("{}: unknown {} '{}'{}", origin, kv.second.IsMap() ? "section" : "key", key,
                                      kv.second.IsMap() ? suggest_section(key) : suggest(key)));
    }
}

std::string Registry::suggest_section(const std::string& name) const
{
    // Sections at the same depth as `name` ("pixl" -> "pixel", "scene.sequnce" -> ...).
    const auto depth = std::count(name.begin(), name.end(), '.');
    std::vector<std::string> sections;
    for (const auto& p : params_) {
        const std::string& k = p->key();
        std::size_t at = 0;
        for (long d = 0; d <= depth && at != std::string::npos; ++d) at = k.find('.', at + (d ? 1 : 0));
        if (at == std::string::npos) continue;
        const std::string sect = k.substr(0, at);
        if (std::find(sections.begin(), sections.end(), sect) == sections.end()) sections.push_back(sect);
    }
    std::string best;
    std::size_t best_d = std::string::npos;
    for (const auto& sct : sections) {
        const auto d = edit_distance(name, sct);
        if (d < best_d) best_d = d, best = sct;
    }
    if (best.empty() || best_d > std::max<std::size_t>(2, name.size() / 3)) return suggest(name);
    return "; did you mean section '" + best + "'?";
}

void Registry::check_single_document(const std::string& text, const std::string& name)
{
    // A second document would be ignored by YAML::Load.  (YAML::LoadAll is not
    // used: on a stray top-level ',' it loops, allocating documents without end.)
    // A document marker "---" or "..." sits at column 0; only one "---" may
    // come, before any content.
    bool content = false;
    {
        std::size_t line_no = 0;
        std::istringstream lines(text);
        for (std::string line; std::getline(lines, line);) {
            ++line_no;
            const bool marker = (line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0) &&
                                (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
            if (marker && (content || line[0] == '.')) {
                const bool more = line[0] == '-' || [&] {
                    for (std::string rest; std::getline(lines, rest);) {
                        const auto b = rest.find_first_not_of(" \t\r");
                        if (b != std::string::npos && rest[b] != '#') return true;
                    }
                    return false;
                }();
                if (more)
                    throw ConfigError(
                        fmt::format("{}:{}: a second YAML document starts here; give one document", name, line_no));
                break;
            }
            const auto b = line.find_first_not_of(" \t\r");
            if (!marker && b != std::string::npos && line[b] != '#' && line[b] != '%') content = true;
        }
    }
}

void Registry::load_yaml_text(const std::string& text, const std::string& name)
{
    check_single_document(text, name);
    // Content: a line that is not blank, a comment, a directive or a document marker.
    bool content = false;
    {
        std::istringstream lines(text);
        for (std::string line; !content && std::getline(lines, line);) {
            const bool marker = (line.rfind("---", 0) == 0 || line.rfind("...", 0) == 0) &&
                                (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
            const auto b = line.find_first_not_of(" \t\r");
            if (!marker && b != std::string::npos && line[b] != '#' && line[b] != '%') content = true;
        }
    }
    YAML::Node root;
    try {
        root = YAML::Load(text);
    } catch (const std::bad_alloc&) {
        throw ConfigError(fmt::format("{}: malformed YAML (the parser ran out of memory)", name));
    } catch (const YAML::ParserException& e) {
        throw ConfigError(fmt::format("{}:{}:{}: malformed YAML: {}", name, e.mark.line + 1, e.mark.column + 1, e.msg));
    } catch (const YAML::Exception& e) {
        throw ConfigError(fmt::format("{}: malformed YAML: {}", name, e.msg));
    }
    if (root.IsNull() && !content) return;  // an empty file sets nothing
    if (root.IsNull())
        throw ConfigError(
            fmt::format("{}: no settings found: the top level must be a map of sections (array:, pixel:, ...)", name));
    if (!root.IsMap())
        throw ConfigError(fmt::format("{}: the top level must be a map of sections (array:, pixel:, ...)", name));
    walk(root, "", name);
}

std::string Registry::read_config_text(const std::string& path)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        throw ConfigError(fmt::format("{}: is a directory, not a config file", path));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ConfigError(fmt::format("{}: cannot read config file", path));
    // Bounded read: /dev/zero or a mistaken multi-GB file must not exhaust memory.
    std::string text;
    std::vector<char> buf(1 << 16);
    while (in.read(buf.data(), std::streamsize(buf.size())) || in.gcount() > 0) {
        text.append(buf.data(), std::size_t(in.gcount()));
        if (text.size() > max_config_bytes)
            throw ConfigError(fmt::format("{}: config file larger than {} MiB (the limit for a configuration)", path,
                                          max_config_bytes >> 20));
    }
    if (in.bad()) throw ConfigError(fmt::format("{}: error while reading config file", path));
    if (text.find('\0') != std::string::npos)
        throw ConfigError(fmt::format("{}: holds NUL bytes: not a YAML text file", path));
    return text;
}

void Registry::load_yaml_file(const std::string& path) { load_yaml_text(read_config_text(path), path); }

std::string Registry::markdown_table() const
{
    // A '|' inside a cell would end it.
    const auto cell = [](std::string t) {
        for (std::size_t i = 0; (i = t.find('|', i)) != std::string::npos; i += 2) t.replace(i, 1, "\\|");
        return t;
    };
    std::string s = "| key | default | unit | range | description |\n|---|---|---|---|---|\n";
    for (const auto& p : params_)
        s += fmt::format("| `{}` | `{}` | {} | {} | {} |\n", p->key(), cell(p->default_text()), cell(p->unit_text()),
                         cell(p->range_text()), cell(p->description()));
    return s;
}

nlohmann::json Registry::to_json() const
{
    nlohmann::json j = nlohmann::json::object();
    for (const auto& p : params_) {
        nlohmann::json* cur = &j;
        std::string rest = p->key();
        for (auto dot = rest.find('.'); dot != std::string::npos; dot = rest.find('.')) {
            cur = &(*cur)[rest.substr(0, dot)];
            rest = rest.substr(dot + 1);
        }
        const std::string v = p->value_text();
        switch (p->kind()) {
        case Param::Kind::real: {
            const double d = std::strtod(v.c_str(), nullptr);
            if (std::isfinite(d))
                (*cur)[rest] = d;
            else
                (*cur)[rest] = v;  // JSON has no infinity: "inf" (switches.r_off)
            break;
        }
        case Param::Kind::integer:
            if (!v.empty() && v[0] != '-')
                (*cur)[rest] = std::strtoull(v.c_str(), nullptr, 10);  // seeds use the full 64 bits
            else
                (*cur)[rest] = std::strtoll(v.c_str(), nullptr, 10);
            break;
        case Param::Kind::boolean: (*cur)[rest] = (v == "true"); break;
        default: (*cur)[rest] = v;
        }
    }
    return j;
}

}  // namespace sehdr::config

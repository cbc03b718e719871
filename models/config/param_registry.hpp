// Named, typed, documented parameters bound to plain struct members.
//
// Every configurable value of the model is registered once with its dotted
// key, default, SI unit, description and valid range (the qbox/VCML habit:
// nothing is configurable without a name, a default and a description).  The
// registry then serves YAML files, `--set KEY=VALUE` overrides, the parameter
// reference in the docs (`sehdr params`) and the config echo in summary.json
// from that single table, so they cannot drift apart.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace YAML {
class Node;
}

namespace sehdr::config {

// Any user-facing configuration problem.  The message names the key, value or
// file; callers print it as is and exit non-zero.
class ConfigError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class Param {
public:
    enum class Kind { real, integer, boolean, text, choice, node };

    Param(std::string key, Kind kind);

    // Fluent set-up, used right after Registry::add_*.
    Param& unit(std::string u);
    Param& describe(std::string d);
    // Closed range [lo, hi]; use open_below/open_above for strict bounds.
    Param& range(double lo, double hi);
    Param& open_below();  // value must be > lo, not >= lo
    Param& open_above();  // value must be < hi
    // Real keys only: also accept +infinity ("inf", ".inf", "infinity").
    Param& allow_infinite();
    // Called after every successful set (a rule between keys, e.g. a default
    // that follows other keys until the key itself is given).
    Param& on_set(std::function<void()> f);

    const std::string& key() const { return key_; }
    Kind kind() const { return kind_; }
    const std::string& unit_text() const { return unit_; }
    const std::string& description() const { return desc_; }
    const std::string& default_text() const { return default_; }
    std::string value_text() const;
    std::string range_text() const;
    const std::vector<std::string>& choices() const { return choices_; }

    // Parses `text` and stores it; `origin` says where it came from
    // ("config.yaml:12", "--set") and is quoted in the error.
    void set_text(const std::string& text, const std::string& origin);
    void set_node(const YAML::Node& node, const std::string& origin);
    bool was_set() const { return set_; }

private:
    friend class Registry;
    std::string key_;
    Kind kind_;
    std::string unit_, desc_, default_;
    double lo_ = -std::numeric_limits<double>::infinity();
    double hi_ = std::numeric_limits<double>::infinity();
    bool lo_open_ = false, hi_open_ = false;
    bool allow_inf_ = false;
    std::vector<std::string> choices_;
    bool set_ = false;
    std::function<void(const std::string&, const std::string&)> parse_;
    std::function<std::string()> show_;
    std::function<void(const YAML::Node&, const std::string&)> take_node_;
    std::function<void()> on_set_;
    void check_range(double v, const std::string& text, const std::string& origin) const;
};

class Registry {
public:
    // Largest config file read (bytes): far above any real configuration.
    static constexpr std::size_t max_config_bytes = std::size_t(4) << 20;

    Registry();
    ~Registry();
    Registry(const Registry&) = delete;
    Registry& operator=(const Registry&) = delete;

    // Each add_* writes the default into the target at once.
    Param& add_real(const std::string& key, double* target, double def);
    Param& add_int(const std::string& key, std::int64_t* target, std::int64_t def);
    Param& add_int(const std::string& key, int* target, int def);
    Param& add_seed(const std::string& key, std::uint64_t* target, std::uint64_t def);
    Param& add_bool(const std::string& key, bool* target, bool def);
    Param& add_text(const std::string& key, std::string* target, std::string def);
    Param& add_choice(const std::string& key, std::string* target, std::string def, std::vector<std::string> choices);
    // A choice stored through `store` and shown by `show` (add_enum's base).
    Param& add_choice_fn(const std::string& key, std::string def, std::vector<std::string> choices,
                         std::function<void(const std::string&)> store, std::function<std::string()> show);
    // An enum bound through its name table, the same table its factory uses.
    template <class E>
    Param& add_enum(const std::string& key, E* target, E def, const std::vector<std::pair<E, std::string>>& names)
    {
        std::vector<std::string> choices;
        std::string def_name;
        for (const auto& [e, n] : names) {
            choices.push_back(n);
            if (e == def) def_name = n;
        }
        *target = def;
        return add_choice_fn(
            key, def_name, choices,
            [target, names](const std::string& t) {
                for (const auto& [e, n] : names)
                    if (n == t) *target = e;
            },
            [target, names] {
                for (const auto& [e, n] : names)
                    if (e == *target) return n;
                return std::string("?");
            });
    }
    // A whole YAML subtree (lists, maps) handed to `take` for its owner to
    // validate; `show` renders the current value for the echo.
    Param& add_node(const std::string& key, std::function<void(const YAML::Node&, const std::string& origin)> take,
                    std::function<std::string()> show);

    // `--set KEY=VALUE`.  Unknown keys are refused with the closest known key.
    void set(const std::string& key, const std::string& value, const std::string& origin);
    void set_assignment(const std::string& kv);  // "a.b=1"

    // YAML: nested maps whose leaves are registered keys.  Unknown or misspelt
    // keys, wrong types and malformed YAML (with line) are ConfigErrors.
    void load_yaml_file(const std::string& path);
    void load_yaml_text(const std::string& text, const std::string& name);

    // The text of a YAML file read in bounded memory (the rules of --config: not a
    // directory, readable, at most max_config_bytes, no NUL bytes); ConfigError
    // naming `path` otherwise.  For every YAML input, not only run configurations.
    static std::string read_config_text(const std::string& path);
    // yaml-cpp reads the first document and ignores the rest: a ConfigError naming
    // `name` and the line where a second document starts.
    static void check_single_document(const std::string& text, const std::string& name);

    const Param* find(const std::string& key) const;
    bool was_set(const std::string& key) const;
    const std::vector<std::unique_ptr<Param>>& params() const { return params_; }

    // Reference table (Markdown) and config echo (JSON object, nested by key).
    std::string markdown_table() const;
    nlohmann::json to_json() const;

private:
    Param& add(std::unique_ptr<Param> p);
    Param* find_mut(const std::string& key);
    std::string suggest(const std::string& key) const;
    std::string suggest_section(const std::string& name) const;
    void walk(const YAML::Node& node, const std::string& prefix, const std::string& file);
    std::vector<std::unique_ptr<Param>> params_;
};

}  // namespace sehdr::config

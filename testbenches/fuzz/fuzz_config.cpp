// libFuzzer target: a configuration through the path of `sehdr run --check`
// (YAML file, --set overrides, validation, scenario extras, stimulus set-up).
// Input: YAML text; each line "#set KEY=VALUE" (a YAML comment, so the seeds
// are ordinary configuration files) is applied afterwards as --set KEY=VALUE.
// Every input must end in a valid configuration or a config::ConfigError:
// any other exception, a crash, a sanitizer finding or a leak is a failure.
#include "app/full_config.hpp"
#include "config/param_registry.hpp"
#include "stimuli/stimulus.hpp"

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

extern "C" int sc_main(int, char**) { return 0; }  // libsystemc wants it; libFuzzer provides main

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    using namespace sehdr;
    // load_yaml_file refuses larger files before parsing them.
    if (size > config::Registry::max_config_bytes) return 0;
    const std::string text(reinterpret_cast<const char*>(data), size);
    config::Registry reg;
    app::FullConfig cfg;
    app::register_all(reg, cfg);
    try {
        reg.load_yaml_text(text, "fuzz.yaml");
        std::istringstream lines(text);
        for (std::string line; std::getline(lines, line);)
            if (line.rfind("#set ", 0) == 0) reg.set_assignment(line.substr(5));
        app::validate_all(cfg);
        app::apply_scenario_extras(cfg);
        if (cfg.scene.sequence.frame_period_s == 0)
            cfg.scene.sequence.frame_period_s = cfg.core.sequencer.frame_period_s;
        // The stimulus (scene, sequence, flicker) only for small arrays: a large
        // valid one costs time, not coverage.
        if (std::int64_t(cfg.core.array.width) * cfg.core.array.height <= 64 * 64)
            (void)stimuli::make_stimulus(cfg.scene, cfg.core.array.width, cfg.core.array.height);
    } catch (const config::ConfigError&) {
        // refused with a message: the expected outcome for most inputs
    }
    return 0;
}

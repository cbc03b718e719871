// Command-line value checks with readable messages. CLI11's PositiveNumber and
// NonNegativeNumber print their bounds with std::to_string: "not in range
// 0.000000 to 1797693134862315708...", a 309-digit DBL_MAX.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdlib>
#include <string>

namespace sehdr::app {

// A whole number >= `lo` that fits an int; the message says which and what was given.
inline CLI::Validator whole_number_at_least(long long lo)
{
    constexpr long long hi = 2147483647;
    return CLI::Validator(
        [lo, hi](std::string& in) -> std::string {
            char* end = nullptr;
            errno = 0;
            const long long v = std::strtoll(in.c_str(), &end, 10);
            const std::string want = "a whole number >= " + std::to_string(lo);
            if (in.empty() || end != in.c_str() + in.size() || errno == ERANGE)
                return "expected " + want + ", got '" + in + "'";
            if (v < lo || v > hi)
                return in + " is out of range: expected " + want + " (at most " + std::to_string(hi) + ")";
            return {};
        },
        lo == 0 ? "NONNEGATIVE" : "INT>=" + std::to_string(lo));
}

}  // namespace sehdr::app

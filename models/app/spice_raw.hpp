// Reader of ngspice's binary raw file (real transient data).
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sehdr::app {

struct RawData {
    std::vector<std::string> names;            // as in the file, e.g. "time", "v(va_0_0)"
    std::vector<std::vector<double>> columns;  // one per name, all the same length
    std::map<std::string, std::size_t> index;  // lower-case name -> column

    std::size_t points() const { return columns.empty() ? 0 : columns[0].size(); }
    // Column of a vector (name or node: "va_0_0" finds "v(va_0_0)"); throws when absent.
    const std::vector<double>& at(const std::string& name) const;
};

// Throws std::runtime_error naming the file on anything malformed.
RawData read_raw_file(const std::filesystem::path& file);

}  // namespace sehdr::app

// frames.csv as the tests read it.
#pragma once

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace sehdr::testing {

using CsvRow = std::map<std::string, std::string>;

inline std::vector<CsvRow> read_csv(const std::string& path)
{
    std::ifstream in(path);
    std::string line;
    std::vector<std::string> cols;
    std::vector<CsvRow> rows;
    if (!std::getline(in, line)) return rows;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) cols.push_back(line);
    while (std::getline(in, line)) {
        CsvRow r;
        std::stringstream ss(line);
        std::string cell;
        for (const auto& c : cols) {
            std::getline(ss, cell, ',');
            r[c] = cell;
        }
        rows.push_back(r);
    }
    return rows;
}

}  // namespace sehdr::testing

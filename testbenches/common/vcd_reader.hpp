// Minimal VCD reader for the tests: value changes of named signals, in ps.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace sehdr::testing {

struct VcdChange {
    std::uint64_t t;
    std::string value;  // "0"/"1" for scalars, the number text for reals
};

// name -> changes; names are the full dotted names below the top scope
// (SystemC's writer turns "chip.probe.p0.va" into nested scopes).
inline std::map<std::string, std::vector<VcdChange>> read_vcd(const std::string& path)
{
    std::ifstream in(path);
    std::map<std::string, std::string> id_to_name;
    std::map<std::string, std::vector<VcdChange>> out;
    std::string line;
    std::uint64_t t = 0;
    bool defs = true;
    std::vector<std::string> scope;
    while (std::getline(in, line)) {
        if (defs) {
            std::istringstream ss(line);
            std::string w;
            ss >> w;
            if (w == "$scope") {
                std::string kind, name;
                ss >> kind >> name;
                scope.push_back(name);
            } else if (w == "$upscope") {
                if (!scope.empty()) scope.pop_back();
            } else if (w == "$var") {
                std::string type, size, id, name;
                ss >> type >> size >> id >> name;
                std::string full;
                for (std::size_t i = 1; i < scope.size(); ++i) full += scope[i] + ".";
                id_to_name[id] = full + name;
            } else if (w == "$enddefinitions") {
                defs = false;
            }
            continue;
        }
        if (line.empty()) continue;
        if (line[0] == '#') {
            t = std::stoull(line.substr(1));
        } else if (line[0] == 'r' || line[0] == 'b') {
            const auto sp = line.find(' ');
            const auto id = line.substr(sp + 1);
            if (id_to_name.count(id)) out[id_to_name[id]].push_back({t, line.substr(1, sp - 1)});
        } else if (line[0] == '0' || line[0] == '1') {
            const auto id = line.substr(1);
            if (id_to_name.count(id)) out[id_to_name[id]].push_back({t, line.substr(0, 1)});
        }
    }
    return out;
}

}  // namespace sehdr::testing

namespace sehdr::testing {

// A real signal the way GTKWave reads it: a record is kept only when its
// printed text differs from the last kept one, and the interpolated analog
// view draws straight lines between the kept records.
struct ViewerTrace {
    std::vector<std::uint64_t> t;
    std::vector<double> v;

    // Value drawn at time tq (ps); before the first record: the first value.
    double at(double tq) const
    {
        if (t.empty()) return 0;
        auto it = std::upper_bound(t.begin(), t.end(), tq, [](double a, std::uint64_t b) { return a < double(b); });
        if (it == t.begin()) return v.front();
        const auto i = std::size_t(it - t.begin()) - 1;
        if (i + 1 >= t.size()) return v.back();
        const double t0 = double(t[i]), t1 = double(t[i + 1]);
        return v[i] + (v[i + 1] - v[i]) * (tq - t0) / (t1 - t0);
    }
};

inline ViewerTrace viewer_trace(const std::vector<VcdChange>& changes)
{
    ViewerTrace out;
    std::string last;
    for (const auto& c : changes) {
        if (!out.t.empty() && c.value == last) continue;
        if (!out.t.empty() && out.t.back() == c.t) {  // two records at one time: the later one counts
            out.v.back() = std::strtod(c.value.c_str(), nullptr);
        } else {
            out.t.push_back(c.t);
            out.v.push_back(std::strtod(c.value.c_str(), nullptr));
        }
        last = c.value;
    }
    return out;
}

}  // namespace sehdr::testing

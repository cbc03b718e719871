#include "app/spice_raw.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace sehdr::app {

namespace {
std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}
}  // namespace

const std::vector<double>& RawData::at(const std::string& name) const
{
    auto it = index.find(lower(name));
    if (it == index.end()) it = index.find("v(" + lower(name) + ")");
    if (it == index.end()) throw std::runtime_error(fmt::format("raw file has no vector {}", name));
    return columns[it->second];
}

RawData read_raw_file(const std::filesystem::path& file)
{
    std::ifstream in(file, std::ios::binary);
    if (!in) throw std::runtime_error(fmt::format("cannot read ngspice raw file {}", file.string()));
    const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto bin = data.find("Binary:\n");
    if (bin == std::string::npos)
        throw std::runtime_error(
            fmt::format("{}: not a binary ngspice raw file (no 'Binary:' section)", file.string()));
    std::istringstream hdr(data.substr(0, bin));
    std::string line;
    long nvars = -1, npoints = -1;
    bool complex = false;
    RawData r;
    while (std::getline(hdr, line)) {
        if (line.rfind("Flags:", 0) == 0)
            complex = line.find("complex") != std::string::npos;
        else if (line.rfind("No. Variables:", 0) == 0)
            nvars = std::stol(line.substr(14));
        else if (line.rfind("No. Points:", 0) == 0)
            npoints = std::stol(line.substr(11));
        else if (line.rfind("Variables:", 0) == 0) {
            for (long i = 0; i < nvars && std::getline(hdr, line); ++i) {
                std::istringstream v(line);
                long idx;
                std::string name;
                if (!(v >> idx >> name) || idx != i)
                    throw std::runtime_error(fmt::format("{}: malformed variable line '{}'", file.string(), line));
                r.names.push_back(name);
            }
        }
    }
    if (complex) throw std::runtime_error(fmt::format("{}: complex data (not a transient analysis)", file.string()));
    if (nvars <= 0 || npoints < 0 || long(r.names.size()) != nvars)
        throw std::runtime_error(fmt::format("{}: malformed header", file.string()));
    const std::size_t need = std::size_t(nvars) * std::size_t(npoints) * sizeof(double);
    if (data.size() - (bin + 8) < need)
        throw std::runtime_error(
            fmt::format("{}: truncated ({} of {} data bytes)", file.string(), data.size() - (bin + 8), need));
    r.columns.assign(std::size_t(nvars), std::vector<double>(std::size_t(npoints)));
    const char* p = data.data() + bin + 8;
    for (long k = 0; k < npoints; ++k)
        for (long i = 0; i < nvars; ++i, p += sizeof(double)) std::memcpy(&r.columns[i][k], p, sizeof(double));
    for (std::size_t i = 0; i < r.names.size(); ++i) r.index[lower(r.names[i])] = i;
    return r;
}

}  // namespace sehdr::app

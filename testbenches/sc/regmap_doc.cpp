// sehdr-regmap-doc: prints the register table generated from the register map, or with
// `--write PAGE` replaces the generated block of PAGE (between the BEGIN/END GENERATED
// REGISTER TABLE markers) with it. Build target `regen-register-doc` runs it on
// docs/models/fpga_registers.md; the test `doc: ...` checks the committed page.
#include "sc/fpga_register_bank.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

namespace {
constexpr const char* BEGIN_MARK = "<!-- BEGIN GENERATED REGISTER TABLE (RegisterBank::map_markdown) -->\n";
constexpr const char* END_MARK = "<!-- END GENERATED REGISTER TABLE -->";
}  // namespace

// sc_main: the register bank links SystemC (sc_time, TLM payloads), whose library owns main().
int sc_main(int argc, char** argv)
{
    const std::string table = sehdr::fpga::RegisterBank::map_markdown();
    if (argc == 1) {
        std::cout << table;
        return 0;
    }
    if (argc != 3 || std::string(argv[1]) != "--write") {
        std::cerr << "usage: sehdr-regmap-doc [--write PAGE.md]\n";
        return 2;
    }
    const std::string path = argv[2];
    std::ifstream in(path);
    if (!in) {
        std::cerr << "sehdr-regmap-doc: cannot read " << path << "\n";
        return 2;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    std::string page = ss.str();
    const auto b = page.find(BEGIN_MARK);
    const auto e = b == std::string::npos ? b : page.find(END_MARK, b);
    if (e == std::string::npos) {
        std::cerr << "sehdr-regmap-doc: " << path << " has no generated register table markers\n";
        return 2;
    }
    const auto start = b + std::string(BEGIN_MARK).size();
    page.replace(start, e - start, table);
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp, std::ios::binary);
        out << page;
        if (!out.flush()) {
            std::cerr << "sehdr-regmap-doc: cannot write " << tmp << "\n";
            return 2;
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::cerr << "sehdr-regmap-doc: cannot replace " << path << "\n";
        return 2;
    }
    return 0;
}

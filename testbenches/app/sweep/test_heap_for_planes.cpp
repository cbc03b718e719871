// prepare_heap_for_planes (models/app/fork_server.cpp): after it, a plane-sized
// allocation lies in a heap region advised for transparent huge pages, on a
// 2 MB range no page of which was touched before, so its first write faults
// one huge page (where the kernel gives them) instead of 150 small ones.  The
// compiler once deleted the allocations that shape the heap and the planes
// landed below the region: this is the test that sees it.
#include "app/fork_server.hpp"

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace {

struct Vma {
    std::uintptr_t lo = 0, hi = 0;
    bool heap = false, hugepage_advised = false;
    long anon_huge_kb = 0;
};

// The mapping of /proc/self/smaps that contains p.
Vma vma_of(const void* p)
{
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    std::ifstream in("/proc/self/smaps");
    std::string line;
    Vma v, found;
    bool inside = false;
    while (std::getline(in, line)) {
        unsigned long lo = 0, hi = 0;
        if (std::sscanf(line.c_str(), "%lx-%lx ", &lo, &hi) == 2 && line.find(" rw") != std::string::npos) {
            if (inside) return found;
            v = Vma{lo, hi, line.find("[heap]") != std::string::npos};
            inside = a >= lo && a < hi;
            if (inside) found = v;
        } else if (inside && line.rfind("AnonHugePages:", 0) == 0) {
            found.anon_huge_kb = std::strtol(line.c_str() + 14, nullptr, 10);
        } else if (inside && line.rfind("VmFlags:", 0) == 0) {
            found.hugepage_advised = line.find(" hg") != std::string::npos;
        }
    }
    return found;
}

bool thp_possible()
{
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string s;
    std::getline(in, s);
    return s.find("[never]") == std::string::npos && !s.empty();
}

}  // namespace

TEST_CASE("heap for planes: a plane lands on an untouched huge-page range", "[sweep][startup]")
{
    sehdr::app::prepare_heap_for_planes();
    constexpr std::size_t plane = 320 * 240 * sizeof(double);  // a QVGA plane of doubles
    auto* p = static_cast<unsigned char*>(std::malloc(plane));
    REQUIRE(p != nullptr);
    const Vma before = vma_of(p);
    if (!before.heap) {
        WARN("the allocator does not use the brk heap here (a sanitizer's allocator?): nothing to check");
        std::free(p);
        return;
    }
    constexpr std::uintptr_t huge = std::uintptr_t(2) << 20;
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    const std::uintptr_t range = a & ~(huge - 1);
    CHECK(before.hugepage_advised);
    // The whole 2 MB range holding the plane's start is inside the advised mapping.
    CHECK(range >= before.lo);
    CHECK(range + huge <= before.hi);
    std::memset(p, 1, plane);
    if (thp_possible()) {
        const Vma after = vma_of(p);
        INFO("AnonHugePages of the plane's mapping after writing it: " << after.anon_huge_kb << " kB");
        CHECK(after.anon_huge_kb >= 2048);
    } else {
        WARN("transparent huge pages are off on this machine: the huge-page count is not checked");
    }
    std::free(p);
}

// The sehdr program's replacement of `operator new[]`: arrays of 2 MB and
// more are placed on transparent huge pages.
//
// Why: SystemC's static initialiser allocates and zero-fills a 3 MB byte heap
// (`sc_temp_heap`) in every process before `main`.  Faulted 4 kB at a time
// that is ~770 page faults, about 10 ms of CPU on this kind of virtual machine
// and a third of a fresh process's start-up; on 2 MB pages it is two faults.
// Smaller arrays, and every other allocation, are unchanged.  Where the kernel
// gives no huge pages (THP off, or `never`) the advice is ignored and the
// memory is ordinary.  The memory comes from the C allocator, so the default
// `operator delete[]` (free) releases it.
//
// Only in the sehdr program (not the libraries, tests or benches), and not
// under AddressSanitizer, whose own replacement checks new/delete pairing.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SEHDR_NO_NEW_REPLACEMENT 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__)
#define SEHDR_NO_NEW_REPLACEMENT 1
#endif

#ifndef SEHDR_NO_NEW_REPLACEMENT

#include <sys/mman.h>

#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kHugePage = std::size_t(2) << 20;  // bytes

void* huge_page_array(std::size_t n)
{
    const std::size_t rounded = (n + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p) ::madvise(p, rounded, MADV_HUGEPAGE);  // advice only: failure leaves ordinary pages
    return p;
}

}  // namespace

void* operator new[](std::size_t n)
{
    void* p = n >= kHugePage ? huge_page_array(n) : nullptr;
    while (!p && !(p = std::malloc(n != 0 ? n : 1))) {  // the standard's new-handler loop
        const std::new_handler handler = std::get_new_handler();
        if (!handler) throw std::bad_alloc();
        handler();
    }
    return p;
}

void* operator new[](std::size_t n, const std::nothrow_t&) noexcept
{
    void* p = n >= kHugePage ? huge_page_array(n) : nullptr;
    return p ? p : std::malloc(n != 0 ? n : 1);
}

#endif

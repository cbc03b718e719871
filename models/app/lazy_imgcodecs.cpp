// cv::imread and cv::imwrite for the sehdr program, with OpenCV's image codecs
// loaded on first use instead of at start-up.
//
// Why: libopencv_imgcodecs brings about 120 shared libraries with it (GDAL,
// GDCM, HDF5, Poppler, ...).  Loading and relocating them, and running their
// static initialisers, cost about 0.2 s of CPU per process, most of a short
// sweep point, although a sweep point with a builtin scene and lean outputs
// never reads or writes an image file.  These definitions are linked into the
// executable (so they win over the library's, which --as-needed then drops) and
// forward to the real functions, loaded with dlopen when first called: the
// same code writes the same bytes.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "app/lazy_library.hpp"

#include <string>
#include <vector>

#ifndef SEHDR_IMGCODECS_LIB
#define SEHDR_IMGCODECS_LIB "libopencv_imgcodecs.so"
#endif

namespace {

void* codecs()
{
    static void* const handle = sehdr::app::lazy::open_library(SEHDR_IMGCODECS_LIB, "image codecs");
    return handle;
}

template <class F>
F* real(const char* mangled)
{
    return sehdr::app::lazy::function<F>(codecs(), "image codecs", mangled);
}

}  // namespace

namespace cv {

Mat imread(const String& filename, int flags)
{
    using F = Mat(const String&, int);
    static F* const f = real<F>("_ZN2cv6imreadERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEEi");
    return f(filename, flags);
}

bool imwrite(const String& filename, InputArray img, const std::vector<int>& params)
{
    using F = bool(const String&, InputArray, const std::vector<int>&);
    static F* const f = real<F>(
        "_ZN2cv7imwriteERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEERKNS_11_InputArrayERKSt6vectorIiSaIiEE");
    return f(filename, img, params);
}

}  // namespace cv

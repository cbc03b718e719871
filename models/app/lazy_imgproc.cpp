// The few OpenCV image-processing and photo functions the sehdr program calls
// (sehdr compare, TMQI), with libopencv_imgproc and libopencv_photo loaded on
// first use instead of at start-up.
//
// Why: libopencv_imgproc's static initialiser fills interpolation tables, about
// a quarter of a bare `sehdr` process's start-up, and libopencv_photo needs
// imgproc; a sweep point (lean outputs, builtin scene) never calls either: the
// tuner's histogram and correlation are the project's own
// (tuner/code_histogram.hpp, tuner/hist_correlation.hpp).  As for the image
// codecs (app/lazy_imgcodecs.cpp): these definitions are linked into the
// executable, so they win over the libraries' and --as-needed drops the eager
// dependencies; each forwards to the real function, found with dlsym in the
// library loaded by dlopen, so the same code computes the same values.  The
// libraries and tests keep linking OpenCV directly.
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/photo.hpp>

#include "app/lazy_library.hpp"

#ifndef SEHDR_IMGPROC_LIB
#define SEHDR_IMGPROC_LIB "libopencv_imgproc.so"
#endif
#ifndef SEHDR_PHOTO_LIB
#define SEHDR_PHOTO_LIB "libopencv_photo.so"
#endif

namespace {

void* imgproc()
{
    static void* const handle = sehdr::app::lazy::open_library(SEHDR_IMGPROC_LIB, "image processing");
    return handle;
}

void* photo()
{
    static void* const handle = sehdr::app::lazy::open_library(SEHDR_PHOTO_LIB, "photo module");
    return handle;
}

template <class F>
F* from_imgproc(const char* mangled)
{
    return sehdr::app::lazy::function<F>(imgproc(), "image processing", mangled);
}

template <class F>
F* from_photo(const char* mangled)
{
    return sehdr::app::lazy::function<F>(photo(), "photo module", mangled);
}

}  // namespace

namespace cv {

void cvtColor(InputArray src, OutputArray dst, int code, int dstCn)
{
    using F = void(InputArray, OutputArray, int, int);
    static F* const f = from_imgproc<F>("_ZN2cv8cvtColorERKNS_11_InputArrayERKNS_12_OutputArrayEii");
    f(src, dst, code, dstCn);
}

void resize(InputArray src, OutputArray dst, Size dsize, double fx, double fy, int interpolation)
{
    using F = void(InputArray, OutputArray, Size, double, double, int);
    static F* const f = from_imgproc<F>("_ZN2cv6resizeERKNS_11_InputArrayERKNS_12_OutputArrayENS_5Size_IiEEddi");
    f(src, dst, dsize, fx, fy, interpolation);
}

void sepFilter2D(InputArray src, OutputArray dst, int ddepth, InputArray kernelX, InputArray kernelY, Point anchor,
                 double delta, int borderType)
{
    using F = void(InputArray, OutputArray, int, InputArray, InputArray, Point, double, int);
    static F* const f =
        from_imgproc<F>("_ZN2cv11sepFilter2DERKNS_11_InputArrayERKNS_12_OutputArrayEiS2_S2_NS_6Point_IiEEdi");
    f(src, dst, ddepth, kernelX, kernelY, anchor, delta, borderType);
}

Ptr<TonemapReinhard> createTonemapReinhard(float gamma, float intensity, float light_adapt, float color_adapt)
{
    using F = Ptr<TonemapReinhard>(float, float, float, float);
    static F* const f = from_photo<F>("_ZN2cv21createTonemapReinhardEffff");
    return f(gamma, intensity, light_adapt, color_adapt);
}

Ptr<TonemapDrago> createTonemapDrago(float gamma, float saturation, float bias)
{
    using F = Ptr<TonemapDrago>(float, float, float);
    static F* const f = from_photo<F>("_ZN2cv18createTonemapDragoEfff");
    return f(gamma, saturation, bias);
}

Ptr<TonemapMantiuk> createTonemapMantiuk(float gamma, float scale, float saturation)
{
    using F = Ptr<TonemapMantiuk>(float, float, float);
    static F* const f = from_photo<F>("_ZN2cv20createTonemapMantiukEfff");
    return f(gamma, scale, saturation);
}

Ptr<MergeMertens> createMergeMertens(float contrast_weight, float saturation_weight, float exposure_weight)
{
    using F = Ptr<MergeMertens>(float, float, float);
    static F* const f = from_photo<F>("_ZN2cv18createMergeMertensEfff");
    return f(contrast_weight, saturation_weight, exposure_weight);
}

Ptr<MergeDebevec> createMergeDebevec()
{
    using F = Ptr<MergeDebevec>();
    static F* const f = from_photo<F>("_ZN2cv18createMergeDebevecEv");
    return f();
}

Ptr<CalibrateDebevec> createCalibrateDebevec(int samples, float lambda, bool random)
{
    using F = Ptr<CalibrateDebevec>(int, float, bool);
    static F* const f = from_photo<F>("_ZN2cv22createCalibrateDebevecEifb");
    return f(samples, lambda, random);
}

}  // namespace cv

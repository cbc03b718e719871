// dlopen and dlsym for the sehdr program's lazily loaded OpenCV modules
// (app/lazy_imgcodecs.cpp, app/lazy_imgproc.cpp): a library opened on first
// use, and a function of it found by its mangled name, with an error naming
// the module when either is missing.
#pragma once

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace sehdr::app::lazy {

// `what` names the module in errors ("image codecs").
inline void* open_library(const char* soname, const char* what)
{
    void* h = dlopen(soname, RTLD_NOW | RTLD_LOCAL);
    if (!h) throw std::runtime_error(std::string("cannot load OpenCV's ") + what + ": " + dlerror());
    return h;
}

template <class F>
F* function(void* library, const char* what, const char* mangled)
{
    void* p = dlsym(library, mangled);  // searched in the library and its dependencies, never in this program
    if (!p) throw std::runtime_error(std::string("OpenCV's ") + what + ": no function " + mangled);
    return reinterpret_cast<F*>(p);
}

}  // namespace sehdr::app::lazy

// The three GLX entry points that OpenCV's static core references (its OpenGL
// interoperability, cv::ogl, which sehdr never uses), defined here so that
// the sehdr program, linked with libopencv_core.a (models/CMakeLists.txt),
// does not need libGLX and the X11 libraries behind it.  They report "no
// OpenGL context", which OpenCV turns into an error should anything ever call
// its OpenGL functions.
extern "C" {
void* glXGetCurrentContext(void) { return nullptr; }
void* glXGetCurrentDisplay(void) { return nullptr; }
void (*glXGetProcAddressARB(const unsigned char* /*name*/))(void) { return nullptr; }
}

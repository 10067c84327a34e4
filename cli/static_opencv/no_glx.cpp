// "No OpenGL context" for the three GLX functions that OpenCV's static core refers to.
//
// They are reached only through OpenCV's OpenGL interop (cv::ogl), which maherp never uses, but
// linking libGLX for them would load GLX, GLdispatch and the X11 libraries at every start of the
// tool (about 1 ms). With no current context and no extension, OpenCV reports OpenGL as
// unavailable, as in a build without OpenGL.
extern "C" {
void* glXGetCurrentContext() { return nullptr; }
void* glXGetCurrentDisplay() { return nullptr; }
void* glXGetProcAddressARB(const unsigned char*) { return nullptr; }
}

// The module's one symbol from glibc 2.35: hypot, which 2.35 reimplemented
// under a new symbol version. Every other library in the wheel needs glibc
// 2.34 at most (OpenBLAS, libgomp, libgfortran), so binding the module's
// hypot to the version glibc has kept since 2.2.5 lets the wheel load on
// glibc 2.34 (RHEL/Rocky/Alma 9). On Linux x86-64 the link wraps every call
// to hypot (-Wl,--wrap=hypot, native/python/CMakeLists.txt) into this
// function; elsewhere it is not linked in.
#include <cmath>

#if defined(__GLIBC__) && defined(__x86_64__)
__asm__(".symver depict_hypot_glibc_2_2_5, hypot@GLIBC_2.2.5");
extern "C" double depict_hypot_glibc_2_2_5(double x, double y);
extern "C" double __wrap_hypot(double x, double y);
extern "C" double __wrap_hypot(double x, double y) { return depict_hypot_glibc_2_2_5(x, y); }
#elif defined(__linux__) && defined(__x86_64__)
// Another C library (musl): its own hypot, unwrapped.
extern "C" double __real_hypot(double x, double y);
extern "C" double __wrap_hypot(double x, double y);
extern "C" double __wrap_hypot(double x, double y) { return __real_hypot(x, y); }
#endif

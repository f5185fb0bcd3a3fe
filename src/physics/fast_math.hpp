// Cheap elementary functions for the small angles of the hot loops: the chord rotation of a
// beam and the orientation of a polygon stay well below 0.3 rad in a bending test, and for
// those the polynomial kernels of fdlibm (Sun Microsystems, 1993, freely distributable:
// s_atan.c, k_sin.c, k_cos.c) are accurate to below one unit in the last place without any
// argument reduction. Larger arguments go to the C library. So results agree with the
// library functions to round-off (at most an ulp or so), not bit for bit.
#pragma once

#include <cmath>

namespace crackle::physics {

/// atan2(y, x). Inline polynomial for x > 0 and |y| < 0.4375 x (|angle| < 23.6°): the
/// |z| < 7/16 branch of fdlibm's atan applied to z = y/x (the division adds half an ulp).
inline double chord_atan2(double y, double x) {
  if (!(x > 0.0) || !(std::abs(y) < 0.4375 * x)) return std::atan2(y, x);
  constexpr double aT0 = 3.33333333333329318027e-01, aT1 = -1.99999999998764832476e-01,
                   aT2 = 1.42857142725034663711e-01, aT3 = -1.11111104054623557880e-01,
                   aT4 = 9.09088713343650656196e-02, aT5 = -7.69187620504482999495e-02,
                   aT6 = 6.66107313738753120669e-02, aT7 = -5.83357013379057348645e-02,
                   aT8 = 4.97687799461593236017e-02, aT9 = -3.65315727442169155270e-02,
                   aT10 = 1.62858201153657823623e-02;
  const double t = y / x;
  const double z = t * t, w = z * z;
  const double s1 = z * (aT0 + w * (aT2 + w * (aT4 + w * (aT6 + w * (aT8 + w * aT10)))));
  const double s2 = w * (aT1 + w * (aT3 + w * (aT5 + w * (aT7 + w * aT9))));
  return t - t * (s1 + s2);
}

/// sin a and cos a. Inline polynomials for |a| < 0.3 (fdlibm's __kernel_sin and the
/// |x| < 0.3 branch of __kernel_cos, with no reduction tail); the library otherwise.
inline void small_sincos(double a, double& s, double& c) {
  if (!(std::abs(a) < 0.3)) {
    s = std::sin(a);
    c = std::cos(a);
    return;
  }
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = a * a;
  const double v = z * a;
  const double rs = S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)));
  s = a + v * (S1 + z * rs);
  const double rc = z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
  c = 1.0 - (0.5 * z - z * rc);
}

}  // namespace crackle::physics

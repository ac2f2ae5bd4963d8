#pragma once
// sin and cos of one angle at once, for the 1 kHz path. In float: one reduction to [-pi/4, pi/4] and two short
// polynomials (the Taylor terms fdlibm's float kernels use, error below 1e-7 there), about a tenth of the
// instructions of newlib's sinf + cosf pair on the Cortex-M4F, and without its 3 KB of argument reduction for
// huge angles. Beyond 6000 rad (no joint's angle: a filter that diverged) and for NaN both are NaN, which the
// filters' health checks catch. In double: std::sin and std::cos (the reference filters of the tests).

#include <cmath>

namespace softjoint::estimation {

struct SinCos {
  float sin;
  float cos;
};

inline SinCos sin_cos(float x) {
  if (!(std::fabs(x) < 6000.0f)) return {NAN, NAN};
  constexpr float kTwoOverPi = 0.636619772f;
  // pi/2 in two parts (Cody and Waite): the first has 12 trailing zero bits, so k times it is exact for
  // |k| < 2^12 (|x| < 6433 rad), and the reduction loses nothing there.
  constexpr float kHalfPiHi = 1.5703125f;
  constexpr float kHalfPiLo = 4.83826792e-4f;
  const float kf = std::nearbyint(x * kTwoOverPi);
  const int quadrant = static_cast<int>(kf) & 3;
  const float r = (x - kf * kHalfPiHi) - kf * kHalfPiLo;
  const float z = r * r;
  const float s = r + r * z * (-1.66666672e-1f + z * (8.33333377e-3f + z * (-1.98412701e-4f + z * 2.75573143e-6f)));
  const float c = 1.0f - 0.5f * z +
                  z * z * (4.16666679e-2f + z * (-1.38888892e-3f + z * (2.48015876e-5f + z * -2.75573143e-7f)));
  switch (quadrant) {
    case 0: return {s, c};
    case 1: return {c, -s};
    case 2: return {-s, -c};
    default: return {-c, s};
  }
}

struct SinCosDouble {
  double sin;
  double cos;
};

inline SinCosDouble sin_cos(double x) { return {std::sin(x), std::cos(x)}; }

}  // namespace softjoint::estimation

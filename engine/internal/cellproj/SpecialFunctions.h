// SPDX-License-Identifier: BSD-3-Clause
// erfcx and Dawson's function in double precision for host and device code:
// the closed-form ray integral for linearly varying extinction needs them,
// and neither libstdc++ nor the C library has them.
#pragma once

#include "Config.h"

#include <math.h>

namespace cellproj
{

// Scaled complementary error function exp(x^2) erfc(x), x >= 0.
CP_INLINE double erfcx(double x)
{
  if (x < 26.0)
  {
    return exp(x * x) * erfc(x);
  }
  // Asymptotic series; at x >= 26 the next term is below 1e-13 relative.
  const double r = 1.0 / (2.0 * x * x);
  return 0.5641895835477563 / x * (1.0 - r * (1.0 - 3.0 * r * (1.0 - 5.0 * r * (1.0 - 7.0 * r))));
}

// Dawson's integral F(x) = exp(-x^2) * integral_0^x exp(t^2) dt.
// Rybicki's method (as in Numerical Recipes) with h = 0.2 and 17 terms,
// which is accurate to double precision; a series near 0, asymptotics far out.
CP_INLINE double dawson(double x)
{
  const double ax = fabs(x);
  if (ax < 0.05)
  {
    const double x2 = x * x;
    return x *
      (1.0 - x2 * (2.0 / 3.0 - x2 * (4.0 / 15.0 - x2 * (8.0 / 105.0 - x2 * (16.0 / 945.0)))));
  }
  if (ax > 50.0)
  {
    const double r = 1.0 / (2.0 * x * x);
    return 0.5 / x * (1.0 + r * (1.0 + 3.0 * r * (1.0 + 5.0 * r)));
  }
  const double h = 0.2;
  const int n0 = 2 * static_cast<int>(0.5 * ax / h + 0.5);
  const double xp = ax - n0 * h;
  double e1 = exp(2.0 * xp * h);
  const double e2 = e1 * e1;
  double d1 = n0 + 1.0;
  double d2 = d1 - 2.0;
  // c_i = exp(-((2i-1)h)^2) by recurrence: c_{i+1} = c_i * q_i, q_{i+1} = q_i * r.
  double c = exp(-h * h);
  const double r = exp(-8.0 * h * h);
  double q = r;
  double sum = 0.0;
  for (int i = 1; i <= 17; ++i, d1 += 2.0, d2 -= 2.0, e1 *= e2)
  {
    sum += c * (e1 / d1 + 1.0 / (d2 * e1));
    c *= q;
    q *= r;
  }
  const double f = 0.5641895835477563 * exp(-xp * xp) * sum;
  return x < 0 ? -f : f;
}

} // namespace cellproj

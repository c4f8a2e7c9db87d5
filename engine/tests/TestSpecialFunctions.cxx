// SPDX-License-Identifier: BSD-3-Clause
// erfcx, Dawson's function and Psi against long-double numerics.
#include "cellproj/Integration.h"
#include "cellproj/SpecialFunctions.h"

#include <gtest/gtest.h>

#include <cmath>

namespace
{
using R = long double;

// Composite Simpson in long double.
template <class F>
R simpson(F f, R a, R b, int n)
{
  const R h = (b - a) / n;
  R s = f(a) + f(b);
  for (int i = 1; i < n; ++i)
    s += f(a + i * h) * ((i & 1) ? 4 : 2);
  return s * h / 3;
}

R dawsonReference(R x)
{
  // exp(-x^2) int_0^x exp(t^2) dt = int_0^x exp(t^2 - x^2) dt (no overflow);
  // for large x only the last 40/x contributes (the rest is below e^-79).
  const R ax = std::fabs(x), lo = ax > 8 ? ax - 40 / ax : 0;
  const R v = simpson([ax](R t) { return std::exp((t - ax) * (t + ax)); }, lo, ax, 400000);
  return x < 0 ? -v : v;
}

R psiReference(R A, R B)
{
  return simpson([A, B](R u) { return std::exp(-(A * u + B * u * u)); }, 0.0L, 1.0L, 200000);
}
} // namespace

TEST(SpecialFunctions, ErfcxMatchesLongDouble)
{
  // Up to 100: beyond, exp(x^2) overflows even a long double.
  for (double x = 0.0; x <= 100.0; x += (x < 30 ? 0.37 : 7.1))
  {
    const R ref = std::exp(static_cast<R>(x) * x) * std::erfc(static_cast<R>(x));
    EXPECT_NEAR(cellproj::erfcx(x) / static_cast<double>(ref), 1.0, 1e-12) << "x=" << x;
  }
}

TEST(SpecialFunctions, DawsonMatchesQuadrature)
{
  for (double x : {-12.0, -3.3, -0.7, -0.01, 0.0, 0.03, 0.049, 0.051, 0.2, 0.5, 0.924, 1.5, 2.7,
         4.0, 7.5, 13.0, 49.0, 51.0, 120.0})
  {
    const double ref = static_cast<double>(dawsonReference(x));
    if (x == 0.0)
      EXPECT_EQ(cellproj::dawson(x), 0.0);
    else
      EXPECT_NEAR(cellproj::dawson(x) / ref, 1.0, 1e-11) << "x=" << x;
  }
}

TEST(SpecialFunctions, PsiMatchesQuadrature)
{
  // A >= 0 and A + B >= 0: every physical case, including rising and falling
  // extinction, tiny and huge optical depths.
  const double as[] = {
    0.0, 1e-7, 1e-5, 1e-3, 0.05, 0.12, 0.2, 0.249, 0.251, 0.6, 0.99, 1.01, 2.0, 9.0, 40.0, 150.0};
  for (double A : as)
    for (double frac : {-1.0, -0.7, -0.3, -1e-4, -1e-9, 0.0, 1e-9, 1e-4, 0.4, 1.0, 3.0, 50.0})
    {
      double B = frac * (A > 0 ? A : 1e-3);
      if (A + B < 0)
        B = -A;
      const double ref = static_cast<double>(psiReference(A, B));
      EXPECT_NEAR(cellproj::psi(A, B), ref, 1e-11 + 1e-9 * ref) << "A=" << A << " B=" << B;
    }
}

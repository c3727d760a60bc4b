// Cubic spline invariants (cf. tests/core/kernel_test.cpp): unit integral, lattice sum, gradient
// against finite differences, W >= 0, W = 0 at and beyond the support h.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sph/kernel_cubic_monaghan1992.h"

namespace {

constexpr double kH = 0.1;
const sph::CubicKernel kK(kH);

TEST(CubicKernel, IntegratesToOne) {
  const int n = 20000;
  const double step = kH / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = i * step;
    const double f = 4 * std::numbers::pi * r * r * kK.w(float(r));
    sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  EXPECT_NEAR(sum * step / 3, 1.0, 1e-3);
}

// Lattice at spacing h/2 (the solvers' setup): sum_j W_ij V = 1 within 0.1%.
TEST(CubicKernel, LatticeSumAtHalfSupportSpacingIsOne) {
  const double s = kH / 2;
  double sum = 0;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j)
      for (int k = -3; k <= 3; ++k) sum += kK.w(float(s * std::sqrt(i * i + j * j + k * k)));
  EXPECT_NEAR(sum * s * s * s, 1.0, 1e-3);
}

TEST(CubicKernel, NonNegativeAndZeroAtAndBeyondH) {
  for (int i = 0; i <= 300; ++i) EXPECT_GE(kK.w(float(kH * 1.5 * i / 300)), 0.0f);
  for (double r : {kH, kH * 1.0001, 2 * kH, 10 * kH}) {
    EXPECT_EQ(kK.w(float(r)), 0.0f) << r;
    EXPECT_EQ(kK.grad_factor(float(r)), 0.0f) << r;
  }
  // Padding of the gather buffers (r = inf) gives exactly 0, not NaN.
  EXPECT_EQ(kK.w(INFINITY), 0.0f);
  EXPECT_EQ(kK.grad_factor(INFINITY), 0.0f);
  EXPECT_TRUE(std::isfinite(kK.grad_factor(0.0f)));
}

TEST(CubicKernel, GradientMatchesFiniteDifferences) {
  const auto w = [](double x, double y, double z) {
    const double q = std::sqrt(x * x + y * y + z * z) / kH;
    const double k = 8.0 / (std::numbers::pi * kH * kH * kH);
    if (q <= 0.5) return k * (6 * q * q * q - 6 * q * q + 1);
    if (q <= 1.0) return 2 * k * std::pow(1 - q, 3);
    return 0.0;
  };
  const double eps = 1e-6 * kH;
  const double dir[3] = {0.48, -0.6, 0.64};
  for (double frac : {0.1, 0.3, 0.45, 0.55, 0.8, 0.95}) {
    const double p[3] = {frac * kH * dir[0], frac * kH * dir[1], frac * kH * dir[2]};
    EXPECT_NEAR(kK.w(float(frac * kH)), w(p[0], p[1], p[2]), 1e-5 * w(0, 0, 0));
    const double g = kK.grad_factor(float(frac * kH));
    for (int a = 0; a < 3; ++a) {
      double hi[3] = {p[0], p[1], p[2]}, lo[3] = {p[0], p[1], p[2]};
      hi[a] += eps;
      lo[a] -= eps;
      const double fd = (w(hi[0], hi[1], hi[2]) - w(lo[0], lo[1], lo[2])) / (2 * eps);
      EXPECT_NEAR(g * p[a], fd, 2e-3 * std::abs(fd) + 1e-2) << "r/h " << frac << " axis " << a;
    }
  }
}

}  // namespace

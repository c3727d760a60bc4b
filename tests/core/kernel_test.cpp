// Kernel invariants (cf. SPlisHSPlasH Tests/Kernel/KernelTests.cpp): unit integral over the
// support, gradient and Laplacian against finite differences, W >= 0, W = 0 at and beyond h.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "sph/kernels.h"

namespace {

constexpr double kH = 0.1;
const sph::MullerKernels kK(kH);

// Integral of 4 pi r^2 W(r) over [0, h], composite Simpson on n intervals.
double radial_integral(const std::function<double(double)>& w, int n = 20000) {
  const double step = kH / n;
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double r = i * step;
    const double f = 4 * std::numbers::pi * r * r * w(r);
    sum += f * (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2));
  }
  return sum * step / 3;
}

TEST(Kernels, Poly6IntegratesToOne) {
  EXPECT_NEAR(radial_integral([](double r) { return kK.w_poly6(float(r * r)); }), 1.0, 0.01);
}

TEST(Kernels, SpikyIntegratesToOne) {
  EXPECT_NEAR(radial_integral([](double r) { return kK.w_spiky(float(r)); }), 1.0, 0.01);
}

TEST(Kernels, ViscosityIntegratesToOne) {
  EXPECT_NEAR(radial_integral([](double r) { return kK.w_visc(float(r)); }), 1.0, 0.01);
}

// A fine lattice sum sum_j W(x_j) dV ~ 1 checks the same normalisation in 3D.
TEST(Kernels, Poly6LatticeSumIsOne) {
  const double s = kH / 20;
  double sum = 0;
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j)
      for (int k = -20; k <= 20; ++k) {
        const double r2 = s * s * (i * i + j * j + k * k);
        sum += kK.w_poly6(float(r2)) * s * s * s;
      }
  EXPECT_NEAR(sum, 1.0, 0.01);
}

TEST(Kernels, NonNegativeAndZeroAtAndBeyondH) {
  for (int i = 0; i <= 200; ++i) {
    const double r = kH * 1.5 * i / 200;
    EXPECT_GE(kK.w_poly6(float(r * r)), 0.0f);
    EXPECT_GE(kK.w_spiky(float(r)), 0.0f);
    EXPECT_GE(kK.w_visc(float(r)), 0.0f);
    EXPECT_GE(kK.visc_laplacian(float(r)), 0.0f);
  }
  for (double r : {kH, kH * 1.0001, 2 * kH, 10 * kH}) {
    EXPECT_EQ(kK.w_poly6(float(r * r)), 0.0f) << r;
    EXPECT_EQ(kK.w_spiky(float(r)), 0.0f) << r;
    EXPECT_EQ(kK.w_visc(float(r)), 0.0f) << r;
    EXPECT_EQ(kK.spiky_grad_factor(float(r)), 0.0f) << r;
    EXPECT_EQ(kK.visc_laplacian(float(r)), 0.0f) << r;
  }
}

// grad W_spiky at a point off the axes against central differences of W_spiky in 3D.
TEST(Kernels, SpikyGradientMatchesFiniteDifferences) {
  const double eps = 1e-5 * kH;
  for (double frac : {0.15, 0.4, 0.7, 0.9}) {
    const double dir[3] = {0.48, -0.6, 0.64};  // unit length
    const double p[3] = {frac * kH * dir[0], frac * kH * dir[1], frac * kH * dir[2]};
    // W_spiky in double precision, so the differences are not limited by float rounding.
    const auto w = [](double x, double y, double z) {
      const double r = std::sqrt(x * x + y * y + z * z);
      return r < kH ? 15.0 / (std::numbers::pi * std::pow(kH, 6)) * std::pow(kH - r, 3) : 0.0;
    };
    EXPECT_NEAR(w(p[0], p[1], p[2]), kK.w_spiky(float(frac * kH)), 1e-5 * w(p[0], p[1], p[2]));
    const double r = frac * kH;
    const double factor = kK.spiky_grad_factor(float(r));
    for (int axis = 0; axis < 3; ++axis) {
      double a[3] = {p[0], p[1], p[2]}, b[3] = {p[0], p[1], p[2]};
      a[axis] += eps;
      b[axis] -= eps;
      const double fd = (w(a[0], a[1], a[2]) - w(b[0], b[1], b[2])) / (2 * eps);
      const double analytic = factor * p[axis];
      EXPECT_NEAR(analytic, fd, 2e-3 * std::abs(fd) + 1e-3) << "r/h " << frac << " axis " << axis;
    }
  }
}

// Laplacian of W_visc: W'' + 2 W' / r, by finite differences in r (double precision formula
// of the kernel, so the check is not limited by float rounding).
TEST(Kernels, ViscosityLaplacianMatchesFiniteDifferences) {
  const auto w = [](double r) {
    const double h = kH;
    return 15.0 / (2 * std::numbers::pi * h * h * h) *
           (-r * r * r / (2 * h * h * h) + r * r / (h * h) + h / (2 * r) - 1);
  };
  // The double-precision formula must agree with the kernel the library evaluates.
  EXPECT_NEAR(w(0.5 * kH), kK.w_visc(float(0.5 * kH)), 1e-4 * w(0.5 * kH));
  const double eps = 1e-4 * kH;
  for (double frac : {0.2, 0.5, 0.8, 0.95}) {
    const double r = frac * kH;
    const double d1 = (w(r + eps) - w(r - eps)) / (2 * eps);
    const double d2 = (w(r + eps) - 2 * w(r) + w(r - eps)) / (eps * eps);
    const double fd = d2 + 2 * d1 / r;
    EXPECT_NEAR(kK.visc_laplacian(float(r)), fd, 1e-3 * std::abs(fd)) << "r/h " << frac;
  }
}

}  // namespace

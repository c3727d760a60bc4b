// Cubic spline kernel of Monaghan 1992, "Smoothed Particle Hydrodynamics" (Annu. Rev. Astron.
// Astrophys. 30), eq. (2.6), written with the support radius h (so q = r/h in [0, 1]) and the
// 3D normalisation 8/(pi h^3), as in SPlisHSPlasH's CubicKernel. Monaghan's own smoothing
// length is h/2. Used by the WCSPH and DFSPH solvers and the Akinci boundary/surface models.
//
// Every function is branch-free (selects after computing both pieces), so the padded inner
// loops over a Neighborhood vectorise; far padding (r2 = inf) gives exactly 0.
#pragma once

#include <cmath>
#include <numbers>

namespace sph {

struct CubicKernel {
  float h = 0, h2 = 0, inv_h = 0;
  float k = 0;  // 8 / (pi h^3)
  float l = 0;  // 48 / (pi h^3)
  float w0 = 0;

  explicit CubicKernel(double h_in = 1.0) {
    const double pi = std::numbers::pi;
    h = static_cast<float>(h_in);
    h2 = static_cast<float>(h_in * h_in);
    inv_h = static_cast<float>(1.0 / h_in);
    k = static_cast<float>(8.0 / (pi * h_in * h_in * h_in));
    l = static_cast<float>(48.0 / (pi * h_in * h_in * h_in));
    w0 = k;
  }

  // W(r) = k (6 q^3 - 6 q^2 + 1) for q <= 1/2, 2 k (1 - q)^3 for q <= 1, else 0.
  float w(float r) const {
    const float q = r * inv_h;
    const float inner = k * (6.0f * q * q * q - 6.0f * q * q + 1.0f);
    const float t = 1.0f - q;
    const float outer = 2.0f * k * t * t * t;
    const float v = q <= 0.5f ? inner : outer;
    return q < 1.0f ? v : 0.0f;
  }

  // grad W = g(r) * r_vec with r_vec = x_i - x_j; returns g(r) (negative inside the support):
  // q <= 1/2: l q (3q - 2) r_hat / h = l (3q - 2) / h^2 * r_vec,
  // else:     -l (1 - q)^2 r_hat / h = -l (1 - q)^2 / (h r) * r_vec.
  // Finite at r = 0 (where r_vec = 0, so the gradient vanishes).
  float grad_factor(float r) const {
    const float q = r * inv_h;
    const float inner = l * (3.0f * q - 2.0f) * inv_h * inv_h;
    const float t = 1.0f - q;
    const float outer = -l * t * t * inv_h / (r > 0.0f ? r : 1.0f);
    const float v = q <= 0.5f ? inner : outer;
    return q < 1.0f ? v : 0.0f;
  }
};

}  // namespace sph

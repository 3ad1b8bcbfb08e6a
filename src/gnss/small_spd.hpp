#pragma once
// Internal: inverse of a small symmetric positive-definite normal matrix by hand-written
// Cholesky. Avoids Eigen's blocked decompositions, whose dynamic-size kernels trip GCC 12
// -Wmaybe-uninitialized false positives under -march=native, and gives a cheap singularity test.

#include <Eigen/Core>

#include <cmath>

namespace navmc::detail {

/// inv = N^-1 for SPD N. Returns false when a pivot falls below rel_tol times the largest
/// diagonal element (rank-deficient or numerically singular geometry).
inline bool invert_spd4(const Eigen::Matrix4d& N, Eigen::Matrix4d& inv, double rel_tol = 1e-12) {
  Eigen::Matrix4d L = Eigen::Matrix4d::Zero();
  const double scale = N.diagonal().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  for (int j = 0; j < 4; ++j) {
    double d = N(j, j);
    for (int k = 0; k < j; ++k) d -= L(j, k) * L(j, k);
    if (!(d > rel_tol * scale)) return false;
    L(j, j) = std::sqrt(d);
    for (int i = j + 1; i < 4; ++i) {
      double s = N(i, j);
      for (int k = 0; k < j; ++k) s -= L(i, k) * L(j, k);
      L(i, j) = s / L(j, j);
    }
  }
  // Solve L L^T X = I column by column.
  for (int c = 0; c < 4; ++c) {
    double y[4];
    for (int i = 0; i < 4; ++i) {
      double s = (i == c) ? 1.0 : 0.0;
      for (int k = 0; k < i; ++k) s -= L(i, k) * y[k];
      y[i] = s / L(i, i);
    }
    for (int i = 3; i >= 0; --i) {
      double s = y[i];
      for (int k = i + 1; k < 4; ++k) s -= L(k, i) * inv(k, c);
      inv(i, c) = s / L(i, i);
    }
  }
  return true;
}

}  // namespace navmc::detail

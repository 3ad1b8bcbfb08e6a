#include "navmc/imu/characterize_allan.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace navmc {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kFlickerFactor = 0.664;  // sqrt(2 ln 2 / pi), IEEE 952 Table C.2
constexpr int kWeightIterations = 4;      // reweighting passes of the term fit
constexpr double kSlopeTolerance = 0.15;  // accepted deviation of a local log-log slope

}  // namespace

StreamingOctaveAllan::StreamingOctaveAllan(std::size_t substeps) : substeps_(substeps) {
  if (substeps == 0 || (substeps & (substeps - 1)) != 0) {
    throw std::invalid_argument("StreamingOctaveAllan: substeps must be a power of two >= 1");
  }
  levels_.push_back(make_level(1));
  levels_.back().push(0.0);  // theta_0
}

StreamingOctaveAllan::Level StreamingOctaveAllan::make_level(std::size_t m) const {
  Level l;
  l.m = m;
  l.stride = m > substeps_ ? m / substeps_ : 1;
  l.ring.assign(4 * m / l.stride + 1, 0.0);
  l.head = l.ring.size() - 1;  // first push lands at index 0
  return l;
}

void StreamingOctaveAllan::update_level(Level& l) {
  const std::size_t lag = l.m / l.stride;
  if (l.filled < 2 * lag + 1) return;
  const double d = l.back(0) - 2.0 * l.back(lag) + l.back(2 * lag);
  l.sum_sq += d * d;
  ++l.terms;
}

void StreamingOctaveAllan::add(double y) {
  theta_ += y;
  ++n_;
  for (Level& l : levels_) {
    // Strides are non-decreasing powers of two: once n is not a multiple, no later one is.
    if ((n_ & (l.stride - 1)) != 0) break;
    l.push(theta_);
    update_level(l);
  }
  // Start the next octave when its first term exists (n = 2 m'); the previous octave's ring
  // spans 4 m = 2 m' samples, so it holds every theta the new octave needs.
  const Level& last = levels_.back();
  const std::size_t next_m = 2 * last.m;
  if (n_ == 2 * next_m) {
    Level nl = make_level(next_m);
    const std::size_t ratio = nl.stride / last.stride;
    const std::size_t count = 2 * next_m / nl.stride;  // strides back to theta_0
    for (std::size_t k = count + 1; k-- > 0;) nl.push(last.back(k * ratio));
    update_level(nl);
    levels_.push_back(std::move(nl));
  }
}

std::vector<AllanPoint> StreamingOctaveAllan::result(double dt) const {
  if (!(dt > 0.0)) throw std::invalid_argument("StreamingOctaveAllan::result: dt must be > 0 (s)");
  std::vector<AllanPoint> out;
  for (const Level& l : levels_) {
    if (l.terms == 0) continue;
    AllanPoint p;
    p.m = l.m;
    p.tau = static_cast<double>(l.m) * dt;
    const double md = static_cast<double>(l.m);
    p.adev = std::sqrt(l.sum_sq / (2.0 * md * md * static_cast<double>(l.terms)));
    p.clusters = n_ / l.m;
    p.rel_sigma = p.clusters >= 2 ? 1.0 / std::sqrt(2.0 * (static_cast<double>(p.clusters) - 1.0))
                                  : std::numeric_limits<double>::infinity();
    out.push_back(p);
  }
  return out;
}

double gauss_markov_avar_unit(double tau, double tc) {
  const double x = tau / tc;
  if (x < 1e-2) {
    // Series of the expression below (3 - 4e^-x + e^-2x = 2x - 2x^3/3 + x^4/2 - 7x^5/30
    // + x^6/12 - ...), which cancels catastrophically for small x; truncation error ~x^5.
    return x * (2.0 / 3.0 + x * (-0.5 + x * (7.0 / 30.0 - x / 12.0)));
  }
  return (2.0 / x) * (1.0 - (3.0 - 4.0 * std::exp(-x) + std::exp(-2.0 * x)) / (2.0 * x));
}

AllanTermFit fit_allan_terms(const std::vector<AllanPoint>& points, std::optional<double> gm_tc,
                             std::uint64_t min_clusters, std::size_t min_m) {
  std::vector<AllanPoint> pts;
  for (const AllanPoint& p : points) {
    if (p.clusters >= min_clusters && p.adev > 0.0 && p.m >= min_m) pts.push_back(p);
  }
  AllanTermFit fit;
  fit.points = pts.size();
  const int n_terms = gm_tc ? 4 : 3;
  if (pts.empty()) return fit;
  const Eigen::Index rows = static_cast<Eigen::Index>(pts.size());
  // Columns: quantization 3/tau^2, white 1/tau, rate random walk tau/3, Gauss-Markov g(tau).
  Eigen::MatrixXd A(rows, n_terms);
  Eigen::VectorXd a(rows);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const double tau = pts[static_cast<std::size_t>(i)].tau;
    A(i, 0) = 3.0 / (tau * tau);
    A(i, 1) = 1.0 / tau;
    A(i, 2) = tau / 3.0;
    if (gm_tc) A(i, 3) = gauss_markov_avar_unit(tau, *gm_tc);
    a(i) = pts[static_cast<std::size_t>(i)].adev * pts[static_cast<std::size_t>(i)].adev;
  }
  Eigen::VectorXd model = a;
  Eigen::VectorXd best_c = Eigen::VectorXd::Zero(n_terms);
  Eigen::MatrixXd best_cov = Eigen::MatrixXd::Zero(n_terms, n_terms);
  double best_chi2 = 0.0;
  for (int iter = 0; iter < kWeightIterations; ++iter) {
    Eigen::VectorXd w(rows);
    for (Eigen::Index i = 0; i < rows; ++i) {
      const double s = 2.0 * pts[static_cast<std::size_t>(i)].rel_sigma * std::max(model(i), 1e-300);
      w(i) = 1.0 / (s * s);
    }
    best_chi2 = std::numeric_limits<double>::infinity();
    // Non-negative least squares by enumeration: the subsets are few (<= 15).
    for (unsigned mask = 1; mask < (1u << n_terms); ++mask) {
      std::vector<int> cols;
      for (int j = 0; j < n_terms; ++j) {
        if (mask & (1u << j)) cols.push_back(j);
      }
      const Eigen::Index k = static_cast<Eigen::Index>(cols.size());
      if (k > rows) continue;
      Eigen::MatrixXd As(rows, k);
      for (Eigen::Index j = 0; j < k; ++j) As.col(j) = A.col(cols[static_cast<std::size_t>(j)]);
      // Scale columns to unit weighted norm: the raw columns span ~10 decades.
      Eigen::VectorXd scale(k);
      for (Eigen::Index j = 0; j < k; ++j) {
        scale(j) = std::sqrt((As.col(j).array().square() * w.array()).sum());
        if (!(scale(j) > 0.0)) scale(j) = 1.0;
        As.col(j) /= scale(j);
      }
      const Eigen::MatrixXd N = As.transpose() * w.asDiagonal() * As;
      const Eigen::VectorXd rhs = As.transpose() * w.asDiagonal() * a;
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(N);
      if (ldlt.info() != Eigen::Success) continue;
      Eigen::VectorXd c = ldlt.solve(rhs);
      if ((c.array() < 0.0).any() || !c.allFinite()) continue;
      const Eigen::VectorXd r = a - As * c;
      const double chi2 = (r.array().square() * w.array()).sum();
      if (chi2 < best_chi2) {
        best_chi2 = chi2;
        best_c.setZero();
        best_cov.setZero();
        const Eigen::MatrixXd cov = ldlt.solve(Eigen::MatrixXd::Identity(k, k));
        for (Eigen::Index j = 0; j < k; ++j) {
          best_c(cols[static_cast<std::size_t>(j)]) = c(j) / scale(j);
          for (Eigen::Index l = 0; l < k; ++l) {
            best_cov(cols[static_cast<std::size_t>(j)], cols[static_cast<std::size_t>(l)]) =
                cov(j, l) / (scale(j) * scale(l));
          }
        }
      }
    }
    if (!std::isfinite(best_chi2)) return fit;
    model = A * best_c;
  }
  fit.quantization = std::sqrt(best_c(0));
  fit.white = std::sqrt(best_c(1));
  fit.rate_random_walk = std::sqrt(best_c(2));
  fit.quantization_sq_sigma = std::sqrt(std::max(best_cov(0, 0), 0.0));
  fit.white_sq_sigma = std::sqrt(std::max(best_cov(1, 1), 0.0));
  fit.rrw_sq_sigma = std::sqrt(std::max(best_cov(2, 2), 0.0));
  if (gm_tc) {
    fit.gm_sigma = std::sqrt(best_c(3));
    fit.gm_sq_sigma = std::sqrt(std::max(best_cov(3, 3), 0.0));
  }
  fit.chi2 = best_chi2;
  return fit;
}

AllanSlopeReading read_allan_slopes(const std::vector<AllanPoint>& points,
                                    std::uint64_t min_clusters) {
  std::vector<AllanPoint> pts;
  for (const AllanPoint& p : points) {
    if (p.clusters >= min_clusters && p.adev > 0.0) pts.push_back(p);
  }
  AllanSlopeReading r;
  r.white = kNaN;
  r.rate_random_walk = kNaN;
  r.floor_adev = kNaN;
  r.floor_tau = kNaN;
  r.bias_instability = kNaN;
  if (pts.empty()) return r;
  const std::size_t n = pts.size();
  std::size_t imin = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (pts[i].adev < pts[imin].adev) imin = i;
  }
  r.floor_adev = pts[imin].adev;
  r.floor_tau = pts[imin].tau;
  r.bias_instability = r.floor_adev / kFlickerFactor;
  r.floor_rel_sigma = pts[imin].rel_sigma;
  if (n < 2) return r;
  // A point is on a line of slope s if a segment next to it has local slope within tolerance.
  const auto on_slope = [&](std::size_t i, double s) {
    const auto seg = [&](std::size_t j) {  // slope of segment j -> j+1
      return std::log(pts[j + 1].adev / pts[j].adev) / std::log(pts[j + 1].tau / pts[j].tau);
    };
    return (i + 1 < n && std::abs(seg(i) - s) <= kSlopeTolerance) ||
           (i > 0 && std::abs(seg(i - 1) - s) <= kSlopeTolerance);
  };
  // Runs of consecutive points on slope s.
  const auto runs = [&](double s) {
    std::vector<std::pair<std::size_t, std::size_t>> out;  // [first, last]
    for (std::size_t i = 0; i < n; ++i) {
      if (!on_slope(i, s)) continue;
      if (!out.empty() && out.back().second + 1 == i) {
        out.back().second = i;
      } else {
        out.emplace_back(i, i);
      }
    }
    return out;
  };
  // White: the run closest to tau = 1 s.
  const auto wr = runs(-0.5);
  if (!wr.empty()) {
    double best = std::numeric_limits<double>::infinity();
    std::pair<std::size_t, std::size_t> pick = wr.front();
    for (const auto& run : wr) {
      for (std::size_t i = run.first; i <= run.second; ++i) {
        const double d = std::abs(std::log(pts[i].tau));
        if (d < best) {
          best = d;
          pick = run;
          r.white_rel_sigma = pts[i].rel_sigma;
        }
      }
    }
    double s = 0.0;
    for (std::size_t i = pick.first; i <= pick.second; ++i) s += std::log(pts[i].adev * std::sqrt(pts[i].tau));
    r.white_points = pick.second - pick.first + 1;
    r.white = std::exp(s / static_cast<double>(r.white_points));
  }
  // Rate random walk: the longest-tau run, and only past the floor.
  const auto kr = runs(0.5);
  if (!kr.empty() && kr.back().second > imin) {
    const auto run = kr.back();
    const std::size_t first = std::max(run.first, imin);
    double s = 0.0;
    for (std::size_t i = first; i <= run.second; ++i) s += std::log(pts[i].adev * std::sqrt(3.0 / pts[i].tau));
    r.rrw_points = run.second - first + 1;
    r.rate_random_walk = std::exp(s / static_cast<double>(r.rrw_points));
    r.rrw_rel_sigma = pts[first].rel_sigma;
  }
  return r;
}

}  // namespace navmc

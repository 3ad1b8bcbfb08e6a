#include "navmc/imu/allan_deviation.hpp"

#include <cmath>
#include <stdexcept>

namespace navmc {

namespace {

double avar_from_integral(const std::vector<double>& theta, double dt, std::size_t m) {
  const std::size_t n = theta.size() - 1;  // number of increments
  if (m < 1 || 2 * m > n) {
    throw std::invalid_argument("overlapping_allan_deviation: need 1 <= m <= N/2");
  }
  // Cancellation in the second difference costs |theta| * 1e-16 absolute: even a 1-hour static
  // accelerometer record (|theta| ~ 3.5e4 m/s) keeps ~1e-12 m/s, far below any sensor noise.
  double sum = 0.0;
  const std::size_t terms = n - 2 * m + 1;
  for (std::size_t k = 0; k < terms; ++k) {
    const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
    sum += d * d;
  }
  const double tau = static_cast<double>(m) * dt;
  return sum / (2.0 * tau * tau * static_cast<double>(terms));
}

std::vector<double> integrate(std::span<const double> increments, double dt) {
  if (!(dt > 0.0)) throw std::invalid_argument("overlapping_allan_deviation: dt must be > 0 (s)");
  std::vector<double> theta(increments.size() + 1);
  theta[0] = 0.0;
  for (std::size_t i = 0; i < increments.size(); ++i) theta[i + 1] = theta[i] + increments[i];
  return theta;
}

}  // namespace

double overlapping_allan_deviation(std::span<const double> increments, double dt, std::size_t m) {
  return std::sqrt(avar_from_integral(integrate(increments, dt), dt, m));
}

std::vector<double> overlapping_allan_deviation(std::span<const double> increments, double dt,
                                                std::span<const std::size_t> ms) {
  const std::vector<double> theta = integrate(increments, dt);
  std::vector<double> out;
  out.reserve(ms.size());
  for (std::size_t m : ms) out.push_back(std::sqrt(avar_from_integral(theta, dt, m)));
  return out;
}

}  // namespace navmc

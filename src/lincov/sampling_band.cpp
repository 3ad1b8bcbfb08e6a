#include "navmc/lincov/sampling_band.hpp"

#include <boost/math/distributions/chi_squared.hpp>
#include <boost/math/distributions/non_central_chi_squared.hpp>

#include <cmath>
#include <stdexcept>

namespace navmc::lincov {

RmsBand rms_ratio_band(long long runs, double alpha) {
  if (runs < 1) throw std::invalid_argument("rms_band: runs must be >= 1");
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("rms_band: alpha must be in (0, 1)");
  const boost::math::chi_squared chi2(static_cast<double>(runs));
  const double n = static_cast<double>(runs);
  return {std::sqrt(boost::math::quantile(chi2, alpha / 2.0) / n),
          std::sqrt(boost::math::quantile(boost::math::complement(chi2, alpha / 2.0)) / n)};
}

RmsBand rms_band(double sigma, long long runs, double alpha) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) throw std::invalid_argument("rms_band: sigma must be finite and >= 0");
  const RmsBand r = rms_ratio_band(runs, alpha);
  return {sigma * r.lo, sigma * r.hi};
}

RmsBand rms_band(double mean, double sd, long long runs, double alpha) {
  if (!std::isfinite(mean)) throw std::invalid_argument("rms_band: mean must be finite");
  if (!(sd >= 0.0) || !std::isfinite(sd)) throw std::invalid_argument("rms_band: sd must be finite and >= 0");
  if (mean == 0.0) return rms_band(sd, runs, alpha);
  const RmsBand r = rms_ratio_band(runs, alpha);  // checks runs and alpha
  (void)r;
  if (sd == 0.0) return {std::abs(mean), std::abs(mean)};
  const double n = static_cast<double>(runs);
  const boost::math::non_central_chi_squared nc(n, n * mean * mean / (sd * sd));
  return {sd * std::sqrt(boost::math::quantile(nc, alpha / 2.0) / n),
          sd * std::sqrt(boost::math::quantile(boost::math::complement(nc, alpha / 2.0)) / n)};
}

}  // namespace navmc::lincov

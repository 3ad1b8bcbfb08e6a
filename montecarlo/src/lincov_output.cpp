#include "navmc/montecarlo/lincov_output.hpp"

#include "navmc/config/toml_table.hpp"
#include "navmc/lincov/sampling_band.hpp"
#include "navmc/montecarlo/results_schema.hpp"
#include "navmc/run/recorded_states.hpp"
#include "navmc/run/run_record.hpp"

#include <algorithm>
#include <stdexcept>

namespace navmc::mc {

namespace {

h5::Id dataset(const h5::Id& g, const std::string& name, std::vector<hsize_t> dims) {
  h5::DatasetSpec spec;
  spec.dims = dims;
  spec.chunk = dims;
  spec.chunk[0] = std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 1024));
  for (hsize_t& d : spec.chunk) d = std::max<hsize_t>(d, 1);
  spec.deflate = 1;
  return h5::create_dataset(g, name, spec);
}

void put(const h5::Id& g, const std::string& name, const std::vector<double>& data, std::vector<hsize_t> dims) {
  const h5::Id d = dataset(g, name, dims);
  if (dims[0] == 0) return;
  h5::write(d, std::vector<hsize_t>(dims.size(), 0), dims, data.data());
}

}  // namespace

LinCovNed lincov_ned(const lincov::NominalPass& nominal, const lincov::LinCovResult& result) {
  LinCovNed out;
  for (const lincov::LinCovRecord& r : result.records) {
    const lincov::NedMoments m = lincov::ned_moments(r, nominal.epochs[r.epoch].truth);
    std::array<double, 9> a{}, b{}, mu{};
    for (int c = 0; c < 9; ++c) {
      a[static_cast<std::size_t>(c)] = std::sqrt(std::max(m.error(c, c), 0.0));
      b[static_cast<std::size_t>(c)] = std::sqrt(std::max(m.filter(c, c), 0.0));
      mu[static_cast<std::size_t>(c)] = m.mean(c);
    }
    out.t.push_back(r.t);
    out.rms.push_back(a);
    out.sigma.push_back(b);
    out.mean.push_back(mu);
  }
  return out;
}

void write_lincov_group(const h5::Id& parent, const std::string& name, const Scenario& scenario,
                        const lincov::NominalPass& nominal, const lincov::LinCovResult& result,
                        const LinCovOutputOptions& options) {
  const h5::Id g = h5::create_group(parent, name);
  const auto K = static_cast<hsize_t>(result.records.size());
  const auto n = static_cast<hsize_t>(result.n_states);
  std::vector<double> t, moment, cov, rms, sigma, mean, variance;
  for (const lincov::LinCovRecord& r : result.records) {
    t.push_back(r.t);
    for (hsize_t i = 0; i < n; ++i) {
      const auto ii = static_cast<Eigen::Index>(i);
      const double mu = r.error_mean.size() > ii ? r.error_mean(ii) : 0.0;
      rms.push_back(std::sqrt(std::max(r.error_moment(ii, ii), 0.0)));
      mean.push_back(mu);
      variance.push_back(std::max(r.error_moment(ii, ii) - mu * mu, 0.0));
      sigma.push_back(std::sqrt(std::max(r.filter_covariance(ii, ii), 0.0)));
      for (hsize_t j = 0; j < n; ++j) {
        moment.push_back(r.error_moment(ii, static_cast<Eigen::Index>(j)));
        cov.push_back(r.filter_covariance(ii, static_cast<Eigen::Index>(j)));
      }
    }
  }
  const LinCovNed ned = lincov_ned(nominal, result);
  std::vector<double> ned_rms, ned_sigma, ned_mean, ned_variance, lo, hi;
  for (std::size_t k = 0; k < ned.t.size(); ++k)
    for (std::size_t c = 0; c < 9; ++c) {
      ned_rms.push_back(ned.rms[k][c]);
      ned_sigma.push_back(ned.sigma[k][c]);
      ned_mean.push_back(ned.mean[k][c]);
      ned_variance.push_back(std::max(ned.rms[k][c] * ned.rms[k][c] - ned.mean[k][c] * ned.mean[k][c], 0.0));
      if (options.runs_equivalent > 0) {
        const double mu = ned.mean[k][c];
        const double sd = std::sqrt(std::max(ned.rms[k][c] * ned.rms[k][c] - mu * mu, 0.0));
        const lincov::RmsBand b = lincov::rms_band(mu, sd, options.runs_equivalent, options.band_alpha);
        lo.push_back(b.lo);
        hi.push_back(b.hi);
      }
    }
  put(g, "time", t, {K});
  put(g, "error_moment", moment, {K, n, n});
  put(g, "filter_covariance", cov, {K, n, n});
  put(g, "rms", rms, {K, n});
  put(g, "sigma", sigma, {K, n});
  put(g, "mean", mean, {K, n});
  put(g, "variance", variance, {K, n});
  put(g, "ned_rms", ned_rms, {K, 9});
  put(g, "ned_mean", ned_mean, {K, 9});
  put(g, "ned_variance", ned_variance, {K, 9});
  put(g, "ned_sigma", ned_sigma, {K, 9});
  if (options.runs_equivalent > 0) {
    put(g, "ned_rms_band_lo", lo, {K, 9});
    put(g, "ned_rms_band_hi", hi, {K, 9});
    h5::write_attr(g, "runs_equivalent", static_cast<std::int64_t>(options.runs_equivalent));
    h5::write_attr(g, "band_alpha", options.band_alpha);
  }
  std::vector<std::string> names, units, ned_names, ned_units;
  // The campaign file's vocabulary for the same filter (run/recorded_states.hpp).
  const state::Layout layout = recorded_layout(scenario);
  if (static_cast<hsize_t>(layout.size()) != n)
    throw std::logic_error("lincov output: " + std::to_string(n) + " LinCov states, the filter's layout has " +
                           std::to_string(layout.size()));
  names = layout.state_names();
  units = layout.state_units();
  for (std::size_t c = 0; c < 9; ++c) {
    ned_names.emplace_back(kNedComponentNames[c]);
    ned_units.emplace_back(kNedComponentUnits[c]);
  }
  h5::write_attr(g, "state_names", names);
  h5::write_attr(g, "state_units", units);
  h5::write_attr(g, "ned_names", ned_names);
  h5::write_attr(g, "ned_units", ned_units);
  h5::write_attr(g, "n_states", static_cast<std::int64_t>(result.n_states));
  h5::write_attr(g, "coupling", to_string(scenario.coupling));
  h5::write_attr(g, "max_augmented_states", static_cast<std::int64_t>(result.max_augmented_states));
  h5::write_attr(g, "gps_selection", "run 0 realisation (random outage selections and dropouts)");
}

void write_cell_lincov(const h5::Id& cell_group, const Scenario& cell_scenario) {
  if (auto m = lincov::lincov_unsupported(cell_scenario)) {
    const h5::Id g = h5::create_group(cell_group, "lincov");
    h5::write_attr(g, "unsupported", *m);
    return;
  }
  const PreparedScenario prep = prepare_scenario(cell_scenario);
  const lincov::NominalPass nom = lincov::build_nominal(prep);
  lincov::LinCovResult res;
  try {
    res = lincov::run_lincov(prep.scenario, nom);
  } catch (const ConfigError& e) {
    // A cell whose runs cannot start either (no t = 0 fix for init = "lsq"): its reason, and the
    // campaign goes on (its runs fail and are counted as such).
    const h5::Id g = h5::create_group(cell_group, "lincov");
    h5::write_attr(g, "unsupported", std::string(e.what()));
    return;
  }
  write_lincov_group(cell_group, "lincov", prep.scenario, nom, res, {});
}

void write_lincov_file(const std::string& path, const Scenario& scenario, const lincov::NominalPass& nominal,
                       const lincov::LinCovResult& result, const LinCovOutputOptions& options) {
  const h5::Id f = h5::create_file(path);
  h5::write_attr(f, "format", kLinCovFormatName);
  h5::write_attr(f, "format_version", std::vector<std::int64_t>{schema::kFormatMajor, schema::kFormatMinor});
  h5::write_attr(f, "scenario", scenario.name);
  h5::write_attr_u64(f, "seed", scenario.seed);
  write_lincov_group(f, "lincov", scenario, nominal, result, options);
  h5::flush(f);
}

}  // namespace navmc::mc

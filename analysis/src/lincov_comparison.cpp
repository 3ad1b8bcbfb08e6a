#include "navmc/analysis/lincov_comparison.hpp"

#include "navmc/lincov/sampling_band.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/run/run_record.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace navmc::analysis {

namespace h5 = mc::h5;

namespace {

std::vector<std::array<double, 9>> read_ned(const h5::Id& g, const char* name) {
  const std::vector<double> v = h5::read_all_double(h5::open_dataset(g, name));
  std::vector<std::array<double, 9>> out(v.size() / 9);
  for (std::size_t k = 0; k < out.size(); ++k)
    for (std::size_t c = 0; c < 9; ++c) out[k][c] = v[9 * k + c];
  return out;
}

}  // namespace

LinCovValueBand lincov_value_band(double lincov_rms, double lincov_mean, double lincov_variance, long long runs,
                                  double alpha) {
  LinCovValueBand b;
  if (!(lincov_mean * lincov_mean > 1e-12 * lincov_rms * lincov_rms)) {
    const lincov::RmsBand r = lincov::rms_band(lincov_rms, runs, alpha);
    b.lo = r.lo;
    b.hi = r.hi;
    return b;
  }
  const lincov::RmsBand r = lincov::rms_band(lincov_mean, std::sqrt(std::max(lincov_variance, 0.0)), runs, alpha);
  b.lo = r.lo;
  b.hi = r.hi;
  b.non_central = true;
  return b;
}

LinCovComparison compare_with_lincov(const CampaignFile& file, const CellInfo& cell, double alpha,
                                     std::optional<double> from_s, int n_blocks) {
  LinCovComparison out;
  out.alpha = alpha;
  const h5::QuietErrors quiet;
  const h5::Id f = h5::open_file_for_reading(file.path());
  const std::string path = cell.group + "/lincov";
  if (!h5::exists(f, path)) return out;
  const h5::Id g = h5::open_group(f, path);
  out.group = true;
  if (h5::has_attr(g, "unsupported")) {
    out.unsupported = h5::read_attr_string(g, "unsupported");
    return out;
  }
  const std::vector<double> t = h5::read_all_double(h5::open_dataset(g, "time"));
  const auto lc = read_ned(g, "ned_rms");
  const auto fs = read_ned(g, "ned_sigma");
  // LinCov's mean and variance (since_minor 3); without them the prediction is taken as zero-mean.
  const bool has_mean = h5::exists(g, "ned_mean");
  const auto mu = has_mean ? read_ned(g, "ned_mean") : std::vector<std::array<double, 9>>(lc.size());
  std::vector<std::array<double, 9>> var = has_mean && h5::exists(g, "ned_variance") ? read_ned(g, "ned_variance") : lc;
  if (!has_mean || !h5::exists(g, "ned_variance"))
    for (std::size_t j = 0; j < var.size(); ++j)
      for (std::size_t c = 0; c < 9; ++c) var[j][c] = lc[j][c] * lc[j][c] - mu[j][c] * mu[j][c];
  const CellStats st = file.stats(cell);
  if (st.time.empty()) return out;
  long long runs = -1;
  for (std::int64_t c : st.count) runs = runs < 0 ? c : std::min<long long>(runs, c);
  if (runs < 2) return out;  // no verdict without an ensemble
  // Epochs present in both (same record schedule: equal times).
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t k = 0, j = 0; k < st.time.size() && j < t.size();) {
    if (std::abs(st.time[k] - t[j]) < 1e-6) {
      if (!from_s || st.time[k] >= *from_s) pairs.emplace_back(k, j);
      ++k, ++j;
    }
    else if (st.time[k] < t[j]) ++k;
    else ++j;
  }
  if (pairs.empty()) return out;
  out.present = true;
  out.runs = runs;
  out.tests = static_cast<int>(pairs.size()) * 9;
  const double alpha_test = alpha / out.tests;
  const lincov::RmsBand band = lincov::rms_ratio_band(runs, alpha_test);
  out.band_lo = band.lo;
  out.band_hi = band.hi;
  const std::size_t nb = std::max<std::size_t>(1, std::min<std::size_t>(static_cast<std::size_t>(n_blocks), pairs.size()));
  out.blocks.resize(nb);
  for (LinCovBlock& b : out.blocks) {
    b.ratio_min.fill(1e300);
    b.ratio_max.fill(0.0);
  }
  for (std::size_t p = 0; p < pairs.size(); ++p) {
    const auto [k, j] = pairs[p];
    std::array<double, 9> ens{};
    for (std::size_t c = 0; c < 9; ++c) ens[c] = st.ned_rms[9 * k + c];
    out.time.push_back(t[j]);
    out.lincov_rms.push_back(lc[j]);
    out.filter_sigma.push_back(fs[j]);
    out.ensemble_rms.push_back(ens);
    const std::size_t bi = p * nb / pairs.size();
    LinCovBlock& b = out.blocks[bi];
    if (p == 0 || (p - 1) * nb / pairs.size() != bi) b.t0 = t[j];
    b.t1 = t[j];
    for (std::size_t c = 0; c < 9; ++c) {
      const double r = ens[c] / lc[j][c];
      b.ratio_min[c] = std::min(b.ratio_min[c], r);
      b.ratio_max[c] = std::max(b.ratio_max[c], r);
      const LinCovValueBand vb = lincov_value_band(lc[j][c], mu[j][c], var[j][c], runs, alpha_test);
      if (vb.non_central) {
        ++b.non_central[c];
        ++out.non_central_tests;
      }
      // The central test stays on the ratio (a zero LinCov RMS is outside, as before).
      const bool inside = vb.non_central ? ens[c] >= vb.lo && ens[c] <= vb.hi : r >= band.lo && r <= band.hi;
      if (!inside) {
        ++b.outside[c];
        ++out.outside;
      }
      const double rf = ens[c] / fs[j][c];
      if (!(rf >= band.lo && rf <= band.hi)) ++out.filter_outside;
    }
  }
  return out;
}

std::string lincov_markdown(const LinCovComparison& c) {
  if (!c.unsupported.empty()) return "### LinCov\n\nNo LinCov prediction for this cell: " + c.unsupported + ".\n\n";
  if (!c.group) return "";
  if (!c.present)
    return "### Ensemble against LinCov\n\nNo verdict: fewer than 2 runs in the statistics, or no record epoch "
           "shared with the LinCov prediction.\n\n";
  std::string md = "### Ensemble against LinCov\n\n";
  md += fmt::format(
      "Ensemble RMS / LinCov RMS of every NED component at {} record epochs ({} runs): band "
      "[{:.3f}, {:.3f}] per value (χ²({}) on N·RMS²/σ², two-sided, Bonferroni over {} tests, family-wise α = {}). "
      "**{} of {} outside** against LinCov; against the filter's own σ {} of {} outside.\n\n",
      c.time.size(), c.runs, c.band_lo, c.band_hi, c.runs, c.tests, c.alpha, c.outside, c.tests, c.filter_outside,
      c.tests);
  md += c.non_central_tests == 0
            ? "Band: central (LinCov predicts a zero mean for every value).\n\n"
            : fmt::format("Band: **non-central** for {} of {} values, where LinCov predicts a non-zero mean m (fixed "
                          "initial or IMU errors): N·RMS²/sd² ~ non-central χ²(N, N·m²/sd²), sd² LinCov's variance "
                          "(marked ⁿᶜ below); central for the others. The filter's σ keeps the central band.\n\n",
                          c.non_central_tests, c.tests);
  md += c.outside == 0
            ? "The ensemble agrees with the linear covariance analysis: the linear model describes this cell.\n\n"
            : "**Nonlinearity diagnostic:** the ensemble leaves LinCov's sampling band. LinCov linearises about the "
              "truth and the filter about its estimate; where the errors grow large (long outages with a low-grade "
              "IMU, large attitude errors) the two part, and the ensemble shows effects the linear model cannot. "
              "This is not a consistency failure of the filter.\n\n";
  md += "| epochs (s) |";
  for (const char* n : kNedComponentNames) md += fmt::format(" {} |", n);
  md += "\n|---|";
  for (std::size_t i = 0; i < 9; ++i) md += "---|";
  md += "\n";
  for (const LinCovBlock& b : c.blocks) {
    md += fmt::format("| {:.0f}–{:.0f} |", b.t0, b.t1);
    for (std::size_t i = 0; i < 9; ++i)
      md += fmt::format(" {:.2f}–{:.2f}{}{} |", b.ratio_min[i], b.ratio_max[i], b.non_central[i] ? "ⁿᶜ" : "",
                        b.outside[i] ? fmt::format(" (**{} out**)", b.outside[i]) : "");
    md += "\n";
  }
  md += "\n(ranges of ensemble RMS / LinCov RMS over each block of epochs)\n\n";
  return md;
}

const char* lincov_outcome(const LinCovComparison& c) {
  if (!c.present) return "no verdict";
  return c.outside == 0 ? "agrees" : "disagrees";
}

}  // namespace navmc::analysis

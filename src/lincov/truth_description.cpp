#include "augmented_state.hpp"

#include "navmc/filter/state_layout.hpp"
#include "navmc/gnss/receiver_clock.hpp"

#include <stdexcept>

namespace navmc::lincov::detail {

namespace {

SourceGroup random_group_of(const ImuComponent& c) {
  const bool a = c.triad == ImuTriad::kAccel;
  switch (c.kind) {
    case ImuComponentKind::kBiasConstant: return a ? SourceGroup::kAccelTurnOn : SourceGroup::kGyroTurnOn;
    case ImuComponentKind::kBiasGaussMarkov: return a ? SourceGroup::kAccelGaussMarkov : SourceGroup::kGyroGaussMarkov;
    case ImuComponentKind::kBiasRandomWalk: return a ? SourceGroup::kAccelRandomWalk : SourceGroup::kGyroRandomWalk;
    case ImuComponentKind::kScaleFactor: return a ? SourceGroup::kAccelScaleFactor : SourceGroup::kGyroScaleFactor;
    case ImuComponentKind::kMisalignment: return a ? SourceGroup::kAccelMisalignment : SourceGroup::kGyroMisalignment;
    case ImuComponentKind::kGSensitivity: return SourceGroup::kGyroGSensitivity;
  }
  throw std::logic_error("unknown ImuComponentKind");
}

bool is_bias(ImuComponentKind k) {
  return k == ImuComponentKind::kBiasConstant || k == ImuComponentKind::kBiasGaussMarkov ||
         k == ImuComponentKind::kBiasRandomWalk;
}

}  // namespace

SourceGroup gps_group(std::size_t source) {
  switch (static_cast<GpsErrorSource>(source)) {
    case GpsErrorSource::kIono: return SourceGroup::kIono;
    case GpsErrorSource::kTropo: return SourceGroup::kTropo;
    case GpsErrorSource::kSatClock: return SourceGroup::kSatClock;
    case GpsErrorSource::kMultipath: return SourceGroup::kMultipath;
  }
  throw std::logic_error("GPS error source without a LinCov budget group");
}

TruthDescription describe_truth(const Scenario& s) {
  TruthDescription d;
  d.n_base = s.coupling == Coupling::kTight ? state::kNx : state::kNxInertial;
  d.offsets = filter::AugmentedOffsets::of(s.filter);
  d.n_f = d.n_base == state::kNx ? d.offsets.n : d.n_base;
  const double beta_a = s.filter.accel_bias.beta();
  const double beta_g = s.filter.gyro_bias.beta();
  for (const ImuComponent& c : imu_linear_components(s.imu)) {
    UComponent u;
    u.c = c;
    u.random_group = random_group_of(c);
    const bool accel = c.triad == ImuTriad::kAccel;
    // A scale factor (misalignment) the filter estimates is a state of eps like a bias
    // (ds = s_hat - s, dm = m_hat - m); its truth dynamics enter eps through the filter's own
    // column -C diag(f) (-C e_x f_y; + and omega for the gyros).
    const filter::FilterConfig& f = s.filter;
    int sf_block = -1, sf_index = c.row;
    double beta_sf = 0.0;
    if (c.kind == ImuComponentKind::kScaleFactor) {
      sf_block = accel ? d.offsets.accel_sf : d.offsets.gyro_sf;
      beta_sf = (accel ? f.accel_scale_factor : f.gyro_scale_factor).process.beta();
    } else if (c.kind == ImuComponentKind::kMisalignment) {
      sf_block = accel ? d.offsets.accel_misalignment : d.offsets.gyro_misalignment;
      beta_sf = (accel ? f.accel_misalignment : f.gyro_misalignment).process.beta();
      for (int k = 0; k < 6; ++k)
        if (filter::kMisalignmentElements[k][0] == c.row && filter::kMisalignmentElements[k][1] == c.col) sf_index = k;
    }
    if (is_bias(c.kind) || sf_block >= 0) {
      const double beta_f = sf_block >= 0 ? beta_sf : (accel ? beta_a : beta_g);
      u.estimated = true;
      u.eps_row = sf_block >= 0 ? sf_block + sf_index : (accel ? state::kBa : state::kBg) + c.row;
      u.coupling = c.beta - beta_f;
      // A component that decays exactly like the filter's estimate drops out of the eps
      // dynamics: its initial value and noise go straight into its eps state.
      u.kept = u.coupling != 0.0;
    } else {
      u.eps_row = accel && c.kind != ImuComponentKind::kGSensitivity ? state::kVel : state::kAtt;
      u.coupling = u.eps_row == state::kVel ? 1.0 : -1.0;
      u.kept = true;
    }
    d.imu.push_back(u);
  }
  d.accel_white_psd = s.imu.accel.white_noise_density.cwiseAbs2();
  d.gyro_white_psd = s.imu.gyro.white_noise_density.cwiseAbs2();
  if (s.gnss.clock.enabled) {
    const ClockPsd psd = clock_psd(s.gnss.clock.oscillator);
    d.clock_sf = psd.S_bias;
    d.clock_sg = psd.S_drift;
  }
  for (std::size_t e = 0; e < kGpsErrorSourceCount; ++e) {
    const GaussMarkovConfig& c = s.gnss.errors[e];
    d.gps_active[e] = c.enabled && c.sigma > 0.0;
    d.gps_tau[e] = c.tau;
  }
  return d;
}

}  // namespace navmc::lincov::detail

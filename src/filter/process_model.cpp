// GCC 12 false positives inside its own AVX-512 intrinsics when Eigen's GEMM kernel is inlined
// with -march=native (GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "navmc/filter/process_model.hpp"

#include "navmc/attitude/rotation.hpp"

namespace navmc::filter {

using state::kAtt;
using state::kBa;
using state::kBg;
using state::kClkBias;
using state::kClkDrift;
using state::kPos;
using state::kVel;

Eigen::Matrix3d gravity_gradient(const EarthModel& earth, const Eigen::Vector3d& r_eb_e) {
  // Step 10 m: truncation ~ (h / |r|)^2 Gamma ~ 1e-17 1/s^2, round-off ~ 1e-15 / 20 ~ 1e-16 1/s^2.
  constexpr double kStep = 10.0;
  Eigen::Matrix3d G;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(j) = kStep;
    G.col(j) = (earth.gravity_ecef(r_eb_e + d) - earth.gravity_ecef(r_eb_e - d)) / (2.0 * kStep);
  }
  // Gravity is a potential gradient: symmetrise away the round-off.
  return 0.5 * (G + G.transpose());
}

const Eigen::Matrix3d& GravityGradientCache::at(const EarthModel& earth,
                                                const Eigen::Vector3d& r_eb_e) {
  if (!valid_ || (r_eb_e - r_).squaredNorm() > kRefreshDistance * kRefreshDistance) {
    gamma_ = gravity_gradient(earth, r_eb_e);
    r_ = r_eb_e;
    valid_ = true;
  }
  return gamma_;
}

state::StateCov error_dynamics(const FilterConfig& cfg, const EarthModel& earth,
                               const LinearizationPoint& lp) {
  state::StateCov F = state::StateCov::Zero();
  const Eigen::Matrix3d Omega_ie = skew(earth.omega_ie_e());
  F.block<3, 3>(kPos, kVel).setIdentity();
  F.block<3, 3>(kVel, kPos) = lp.gravity_gradient;
  F.block<3, 3>(kVel, kVel) = -2.0 * Omega_ie;
  F.block<3, 3>(kVel, kAtt) = skew(lp.f_ib_e);
  F.block<3, 3>(kVel, kBa) = -lp.C_b_e;
  F.block<3, 3>(kAtt, kAtt) = -Omega_ie;
  F.block<3, 3>(kAtt, kBg) = lp.C_b_e;
  F.block<3, 3>(kBa, kBa) = -cfg.accel_bias.beta() * Eigen::Matrix3d::Identity();
  F.block<3, 3>(kBg, kBg) = -cfg.gyro_bias.beta() * Eigen::Matrix3d::Identity();
  F(kClkBias, kClkDrift) = 1.0;
  return F;
}

state::StateCov continuous_process_noise(const FilterConfig& cfg) {
  state::StateCov Qc = state::StateCov::Zero();
  const double s = cfg.process_noise_scale;
  Qc.block<3, 3>(kVel, kVel).diagonal().setConstant(s * cfg.accel_vrw_psd);
  Qc.block<3, 3>(kAtt, kAtt).diagonal().setConstant(s * cfg.gyro_arw_psd);
  Qc.block<3, 3>(kBa, kBa).diagonal().setConstant(s * cfg.accel_bias.driving_psd());
  Qc.block<3, 3>(kBg, kBg).diagonal().setConstant(s * cfg.gyro_bias.driving_psd());
  Qc(kClkBias, kClkBias) = s * cfg.clock_sf;
  Qc(kClkDrift, kClkDrift) = s * cfg.clock_sg;
  return Qc;
}

template <int N>
Discretized<N> discretize(const Eigen::Matrix<double, N, N>& F,
                          const Eigen::Matrix<double, N, N>& Qc, double T) {
  using Mat = Eigen::Matrix<double, N, N>;
  const Mat FT = F * T;
  Discretized<N> d;
  d.Phi = Mat::Identity() + FT + 0.5 * FT * FT;
  const Mat FQ = F * Qc;
  const Mat A = FQ + FQ.transpose();  // F Qc + Qc F^T (Qc symmetric)
  const Mat FA = F * A;
  d.Qd = Qc * T + A * (0.5 * T * T) + (FA + FA.transpose()) * (T * T * T / 6.0);
  return d;
}

namespace {

using M3 = Eigen::Matrix3d;

// out (3 x N, row-major) += A (3x3) * B (3 consecutive rows of a row-major N-column matrix).
// Plain loops over contiguous rows: the compiler vectorises the j loop.
template <int N>
inline void add_block_times_rows(double* __restrict out, const M3& A, const double* __restrict B) {
  for (int i = 0; i < 3; ++i) {
    const double a0 = A(i, 0), a1 = A(i, 1), a2 = A(i, 2);
    double* __restrict o = out + i * N;
    for (int j = 0; j < N; ++j) o[j] += a0 * B[j] + a1 * B[N + j] + a2 * B[2 * N + j];
  }
}

}  // namespace

// Derivation (blocks p = dr, v = dv, a = psi, b = dba, g = dbg, c = clock; I = I3):
//   F: F_pv = I, F_vp = G (gravity gradient), F_vv = -2W (W = [omega_ie x]), F_va = S = [f x],
//      F_vb = -C, F_aa = -W, F_ag = C, F_bb = -beta_a I, F_gg = -beta_g I, F_cc = [[0,1],[0,0]].
//   F^2 non-zero blocks: (p,.) = F_v. ; (v,p) = -2WG, (v,v) = G + 4W^2, (v,a) = -2WS - SW,
//      (v,b) = 2WC + beta_a C, (v,g) = SC ; (a,a) = W^2, (a,g) = -WC - beta_g C.
//   Qc = diag(0, qv I, qa I, qb I, qg I, sf, sg);  A = F Qc + Qc F^T:
//      A_pv = qv I, A_va = qa S, A_vb = -qb C, A_ag = qg C, A_bb = -2 beta_a qb I,
//      A_gg = -2 beta_g qg I, A_cc = [[0, sg], [sg, 0]]  (A_vv = A_aa = 0: W is skew).
//   D = F A + (F A)^T:
//      D_pp = 2 qv I, D_pv = 2 qv W, D_pa = qa S, D_pb = -qb C,
//      D_vv = qv (G + G^T) + 2 qa S S^T + 2 qb C C^T, D_va = -2 qa W S + qa S W,
//      D_vb = 2 qb W C + 3 beta_a qb C, D_vg = qg S C, D_aa = 2 qg C C^T,
//      D_ag = -qg W C - 3 beta_g qg C, D_bb = 4 beta_a^2 qb I, D_gg = 4 beta_g^2 qg I,
//      D_cc = [[2 sg, 0], [0, 0]].
//   Q_d = Qc T + A T^2/2 + D T^3/6 (C C^T is kept: the mean attitude is not exactly orthogonal).
template <int N>
void propagate_covariance(const FilterConfig& cfg, const EarthModel& earth,
                                          const LinearizationPoint& lp, double T,
                                          Eigen::Matrix<double, N, N>& P) {
  static_assert(N == state::kNx || N == state::kNxInertial);
  constexpr bool kClock = (N == state::kNx);
  constexpr int p = kPos, v = kVel, a = kAtt, b = kBa, g = kBg;
  const M3 I = M3::Identity();
  const M3 W = skew(earth.omega_ie_e());
  const M3& G = lp.gravity_gradient;
  const M3 S = skew(lp.f_ib_e);
  const M3& C = lp.C_b_e;
  const double beta_a = cfg.accel_bias.beta(), beta_g = cfg.gyro_bias.beta();
  const double T2 = 0.5 * T * T;

  // Phi = I + F T + F^2 T^2 / 2, non-zero blocks of the navigation rows.
  const M3 WW = W * W;
  const M3 WC = W * C;
  const M3 SC = S * C;
  const M3 Phi_pp = I + G * T2;
  const M3 Phi_pv = I * T - W * (2.0 * T2);
  const M3 Phi_pa = S * T2;
  const M3 Phi_pb = -C * T2;
  const M3 Phi_vp = G * T - (W * G) * (2.0 * T2);
  const M3 Phi_vv = I - W * (2.0 * T) + (G + 4.0 * WW) * T2;
  const M3 Phi_va = S * T - (2.0 * (W * S) + S * W) * T2;
  const M3 Phi_vb = -C * T + (2.0 * WC + beta_a * C) * T2;
  const M3 Phi_vg = SC * T2;
  const M3 Phi_aa = I - W * T + WW * T2;
  const M3 Phi_ag = C * T - (WC + beta_g * C) * T2;
  const double phi_b = 1.0 - beta_a * T + beta_a * beta_a * T2;
  const double phi_g = 1.0 - beta_g * T + beta_g * beta_g * T2;

  // X = [Phi_nn Phi_nr] P, 9 x N row-major, from the 11 non-zero 3x3 blocks; P is symmetric,
  // so its column-major storage is also P row-major.
  alignas(64) double X[9 * N] = {};
  const double* Pr = P.data();
  add_block_times_rows<N>(X, Phi_pp, Pr + p * N);
  add_block_times_rows<N>(X, Phi_pv, Pr + v * N);
  add_block_times_rows<N>(X, Phi_pa, Pr + a * N);
  add_block_times_rows<N>(X, Phi_pb, Pr + b * N);
  add_block_times_rows<N>(X + 3 * N, Phi_vp, Pr + p * N);
  add_block_times_rows<N>(X + 3 * N, Phi_vv, Pr + v * N);
  add_block_times_rows<N>(X + 3 * N, Phi_va, Pr + a * N);
  add_block_times_rows<N>(X + 3 * N, Phi_vb, Pr + b * N);
  add_block_times_rows<N>(X + 3 * N, Phi_vg, Pr + g * N);
  add_block_times_rows<N>(X + 6 * N, Phi_aa, Pr + a * N);
  add_block_times_rows<N>(X + 6 * N, Phi_ag, Pr + g * N);
  const Eigen::Map<const Eigen::Matrix<double, 9, N, Eigen::RowMajor>> Xm(X);

  // Process noise (Qc diagonal, isotropic per block).
  const double s = cfg.process_noise_scale;
  const double qv = s * cfg.accel_vrw_psd, qa = s * cfg.gyro_arw_psd;
  const double qb = s * cfg.accel_bias.driving_psd(), qg = s * cfg.gyro_bias.driving_psd();
  const double T3 = T * T * T / 6.0;
  const M3 CCt = C * C.transpose();

  // Rest-rest block first: it reads only the old P_rr, which nothing below reads.
  {
    const double qbb = qb * T - beta_a * qb * T * T + 4.0 * beta_a * beta_a * qb * T3;
    const double qgg = qg * T - beta_g * qg * T * T + 4.0 * beta_g * beta_g * qg * T3;
    P.template block<3, 3>(b, b) = phi_b * phi_b * P.template block<3, 3>(b, b) + qbb * I;
    P.template block<3, 3>(g, g) = phi_g * phi_g * P.template block<3, 3>(g, g) + qgg * I;
    const M3 Pbg = phi_b * phi_g * P.template block<3, 3>(b, g);
    P.template block<3, 3>(b, g) = Pbg;
    P.template block<3, 3>(g, b) = Pbg.transpose();
    if constexpr (kClock) {
      constexpr int c = state::kClkBias, d = state::kClkDrift;
      const double sf = s * cfg.clock_sf, sg = s * cfg.clock_sg;
      for (int r = b; r < c; ++r) {
        const double phi = r < g ? phi_b : phi_g;
        const double x0 = phi * (P(r, c) + T * P(r, d));
        const double x1 = phi * P(r, d);
        P(r, c) = P(c, r) = x0;
        P(r, d) = P(d, r) = x1;
      }
      const double p00 = P(c, c), p01 = P(c, d), p11 = P(d, d);
      const double q01 = p01 + T * p11;
      P(c, c) = p00 + T * p01 + T * q01 + sf * T + 2.0 * sg * T3;
      P(c, d) = P(d, c) = q01 + sg * T2;
      P(d, d) = p11 + sg * T;
    }
  }

  // Navigation-rest blocks: X_r Phi_rr^T (no process noise between them but Q_vb, Q_ag).
  for (int i = 0; i < 9; ++i) {
    for (int j = b; j < g; ++j) P(i, j) = phi_b * Xm(i, j);
    for (int j = g; j < state::kBg + 3; ++j) P(i, j) = phi_g * Xm(i, j);
    if constexpr (kClock) {
      P(i, state::kClkBias) = Xm(i, state::kClkBias) + T * Xm(i, state::kClkDrift);
      P(i, state::kClkDrift) = Xm(i, state::kClkDrift);
    }
  }
  P.template block<3, 3>(v, b) +=
      -qb * T2 * C + (2.0 * qb * WC + 3.0 * beta_a * qb * C) * T3;
  P.template block<3, 3>(a, g) += qg * T2 * C - (qg * WC + 3.0 * beta_g * qg * C) * T3;
  P.template block<3, 3>(p, b) += -qb * T3 * C;
  P.template block<3, 3>(v, g) += (qg * T3) * SC;
  for (int i = 0; i < 9; ++i) {
    for (int j = b; j < N; ++j) P(j, i) = P(i, j);
  }

  // Navigation-navigation block: P'_nn = X_n Gn^T with Gn = Phi(0:9, 0:15); row i of P'_nn is
  // sum_k X(i, k) Gn(:, k) over the columns of the column-major Gn.
  Eigen::Matrix<double, 9, 15> Gn = Eigen::Matrix<double, 9, 15>::Zero();
  Gn.template block<3, 3>(p, p) = Phi_pp;
  Gn.template block<3, 3>(p, v) = Phi_pv;
  Gn.template block<3, 3>(p, a) = Phi_pa;
  Gn.template block<3, 3>(p, b) = Phi_pb;
  Gn.template block<3, 3>(v, p) = Phi_vp;
  Gn.template block<3, 3>(v, v) = Phi_vv;
  Gn.template block<3, 3>(v, a) = Phi_va;
  Gn.template block<3, 3>(v, b) = Phi_vb;
  Gn.template block<3, 3>(v, g) = Phi_vg;
  Gn.template block<3, 3>(a, a) = Phi_aa;
  Gn.template block<3, 3>(a, g) = Phi_ag;
  alignas(64) double Y[9 * 9];
  {
    const double* __restrict Gd = Gn.data();
    for (int i = 0; i < 9; ++i) {
      double row[9] = {};
      const double* __restrict x = X + i * N;
      for (int k = 0; k < 15; ++k) {
        const double xk = x[k];
        for (int j = 0; j < 9; ++j) row[j] += xk * Gd[k * 9 + j];
      }
      for (int j = 0; j < 9; ++j) Y[i * 9 + j] = row[j];
    }
  }
  // Upper triangle of the symmetrised product, then Q_d (upper blocks), then mirror.
  for (int i = 0; i < 9; ++i) {
    P(i, i) = Y[i * 9 + i];
    for (int j = i + 1; j < 9; ++j) P(i, j) = 0.5 * (Y[i * 9 + j] + Y[j * 9 + i]);
  }
  P.template block<3, 3>(p, p) += (2.0 * qv * T3) * I;
  P.template block<3, 3>(p, v) += qv * T2 * I + (2.0 * qv * T3) * W;
  P.template block<3, 3>(p, a) += (qa * T3) * S;
  P.template block<3, 3>(v, v) +=
      qv * T * I + (qv * (G + G.transpose()) + 2.0 * qa * S * S.transpose() + 2.0 * qb * CCt) * T3;
  P.template block<3, 3>(v, a) += qa * T2 * S + (qa * (S * W) - 2.0 * qa * (W * S)) * T3;
  P.template block<3, 3>(a, a) += qa * T * I + (2.0 * qg * T3) * CCt;
  for (int i = 0; i < 9; ++i) {
    for (int j = i + 1; j < 9; ++j) P(j, i) = P(i, j);
  }
  // Bias diagonal blocks: phi^2 P + q I keeps an exactly symmetric P exactly symmetric; this
  // guards against an input that is symmetric only to rounding.
  const M3 Bbb = P.template block<3, 3>(b, b), Bgg = P.template block<3, 3>(g, g);
  P.template block<3, 3>(b, b) = 0.5 * (Bbb + Bbb.transpose());
  P.template block<3, 3>(g, g) = 0.5 * (Bgg + Bgg.transpose());
}

template void propagate_covariance<state::kNx>(const FilterConfig&, const EarthModel&,
                                               const LinearizationPoint&, double,
                                               Eigen::Matrix<double, state::kNx, state::kNx>&);
template void propagate_covariance<state::kNxInertial>(
    const FilterConfig&, const EarthModel&, const LinearizationPoint&, double,
    Eigen::Matrix<double, state::kNxInertial, state::kNxInertial>&);

template Discretized<state::kNx> discretize<state::kNx>(const state::StateCov&,
                                                        const state::StateCov&, double);
template Discretized<state::kNxInertial> discretize<state::kNxInertial>(
    const Eigen::Matrix<double, state::kNxInertial, state::kNxInertial>&,
    const Eigen::Matrix<double, state::kNxInertial, state::kNxInertial>&, double);

}  // namespace navmc::filter

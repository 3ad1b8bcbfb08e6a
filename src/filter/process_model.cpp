// GCC 12 false positives inside its own AVX-512 intrinsics when Eigen's GEMM kernel is inlined
// with -march=native (GCC PR 105593).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#include "navmc/filter/process_model.hpp"

#include "navmc/attitude/rotation.hpp"

#include <array>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
#include <stdexcept>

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

// Padded row width of the working arrays: a multiple of 8 doubles, so that every row operation
// below is a whole number of 512-bit (or 256-bit) vectors and needs no remainder loop.
constexpr int kW = 24;   // >= 17 columns of P / X
constexpr int kWt = 16;  // >= 9 columns of X^T

// out (3 rows, stride S) = sum_k A_k (3x3) * in_k (3 consecutive rows, stride S). One Eigen
// expression per output row: all 3K terms are summed packet by packet in registers, so each
// output row is written once and each input row read once per term (fusing the blocks of a row
// measured ~35 % faster than accumulating block by block through memory). Rows are 64-byte
// aligned maps of compile-time length S, i.e. S/8 AVX-512 packets.
// out (3 rows, stride S) = sum_k A_k (3x3) * in_k (3 consecutive rows, stride S), the K blocks
// of one row block of Phi fused: the 3 x S outputs stay in registers and every input packet is
// loaded once for all three output rows. With AVX-512 this is written with intrinsics (GCC 12
// vectorises neither the plain loops nor a many-term Eigen expression of this shape well:
// measured 1.4-1.5x slower than block-by-block); elsewhere the portable Eigen form.
template <int S, std::size_t NK>
inline void block_row_sum(double* __restrict out, const std::array<const M3*, NK>& A,
                          const std::array<const double*, NK>& in) {
#if defined(__AVX512F__)
  static_assert(S % 8 == 0);
  constexpr int kP = S / 8;
  __m512d acc[3][kP];
  for (int i = 0; i < 3; ++i) {
    for (int q = 0; q < kP; ++q) acc[i][q] = _mm512_setzero_pd();
  }
  for (std::size_t k = 0; k < NK; ++k) {
    const M3& Ak = *A[k];
    for (int c = 0; c < 3; ++c) {
      const double* x = in[k] + c * S;
      const __m512d b0 = _mm512_set1_pd(Ak(0, c)), b1 = _mm512_set1_pd(Ak(1, c)),
                    b2 = _mm512_set1_pd(Ak(2, c));
      for (int q = 0; q < kP; ++q) {
        const __m512d xq = _mm512_load_pd(x + 8 * q);
        acc[0][q] = _mm512_fmadd_pd(b0, xq, acc[0][q]);
        acc[1][q] = _mm512_fmadd_pd(b1, xq, acc[1][q]);
        acc[2][q] = _mm512_fmadd_pd(b2, xq, acc[2][q]);
      }
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int q = 0; q < kP; ++q) _mm512_store_pd(out + i * S + 8 * q, acc[i][q]);
  }
#else
  using Row = Eigen::Map<Eigen::Matrix<double, 1, S>, Eigen::Aligned64>;
  using ConstRow = Eigen::Map<const Eigen::Matrix<double, 1, S>, Eigen::Aligned64>;
  for (int i = 0; i < 3; ++i) Row(out + i * S).setZero();
  for (std::size_t k = 0; k < NK; ++k) {
    const ConstRow r0(in[k]), r1(in[k] + S), r2(in[k] + 2 * S);
    for (int i = 0; i < 3; ++i) {
      Row(out + i * S) += (*A[k])(i, 0) * r0 + (*A[k])(i, 1) * r1 + (*A[k])(i, 2) * r2;
    }
  }
#endif
}

// W = [omega x] for omega = (0, 0, w) (ECEF: the Earth turns about z) has two non-zeros, so
// W X and X W are row / column swaps with a sign: no 3x3 product needed.
inline M3 w_times(double w, const M3& X) {
  M3 R;
  R.row(0) = -w * X.row(1);
  R.row(1) = w * X.row(0);
  R.row(2).setZero();
  return R;
}
inline M3 times_w(const M3& X, double w) {
  M3 R;
  R.col(0) = w * X.col(1);
  R.col(1) = -w * X.col(0);
  R.col(2).setZero();
  return R;
}

// out (9 rows, stride S) = [Phi_nn Phi_nr] * in over the 11 non-zero blocks of the navigation
// rows of Phi: p row: pp pv pa pb; v row: vp vv va vb vg; a row: aa ag. `in` holds at least the
// 15 rows p v a b g (stride S).
struct NavPhi {
  M3 pp, pv, pa, pb, vp, vv, va, vb, vg, aa, ag;
};

template <int S>
inline void nav_phi_times(double* out, const NavPhi& F, const double* in) {
  constexpr int p = state::kPos, v = state::kVel, a = state::kAtt, b = state::kBa, g = state::kBg;
  const double* ip = in + p * S;
  const double* iv = in + v * S;
  const double* ia = in + a * S;
  const double* ib = in + b * S;
  const double* ig = in + g * S;
  block_row_sum<S, 4>(out, {&F.pp, &F.pv, &F.pa, &F.pb}, {ip, iv, ia, ib});
  block_row_sum<S, 5>(out + 3 * S, {&F.vp, &F.vv, &F.va, &F.vb, &F.vg}, {ip, iv, ia, ib, ig});
  block_row_sum<S, 2>(out + 6 * S, {&F.aa, &F.ag}, {ia, ig});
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
//
// Evaluation order (n = navigation rows 0..8, r = rest):
//   1. Pw = P copied into rows of width kW (zero padding), so every row operation is whole vectors;
//   2. X = [Phi_nn Phi_nr] P (9 x N) from the 11 non-zero 3x3 blocks;
//   3. P'_nn = Phi_n X_n^T (symmetric, so equal to X_n Phi_n^T) from X^T, again 11 block rows;
//   4. P'_nr = X_r Phi_rr^T, P'_rr = Phi_rr P_rr Phi_rr^T element-wise (Phi_rr is diagonal but
//      for the 2x2 clock block); Q_d added from its closed-form blocks.
template <int N>
void propagate_covariance(const FilterConfig& cfg, const EarthModel& earth,
                          const LinearizationPoint& lp, double T, Eigen::Matrix<double, N, N>& P) {
  static_assert(N == state::kNx || N == state::kNxInertial);
  static_assert(N <= kW);
  constexpr bool kClock = (N == state::kNx);
  constexpr int p = kPos, v = kVel, a = kAtt, b = kBa, g = kBg;
  constexpr int kNav = 9, kNavRest = 15;  // navigation rows; rows that Phi_nav touches
  const M3 I = M3::Identity();
  const Eigen::Vector3d omega_ie_e = earth.omega_ie_e();
  if (omega_ie_e.x() != 0.0 || omega_ie_e.y() != 0.0) {
    throw std::invalid_argument("propagate_covariance: the Earth rate must be along ECEF z");
  }
  const double w = omega_ie_e.z();
  const M3 W = skew(omega_ie_e);
  const M3& G = lp.gravity_gradient;
  const M3 S = skew(lp.f_ib_e);
  const M3& C = lp.C_b_e;
  const double beta_a = cfg.accel_bias.beta(), beta_g = cfg.gyro_bias.beta();
  const double T2 = 0.5 * T * T;
  const double T3 = T * T * T / 6.0;

  // Phi = I + F T + F^2 T^2 / 2, non-zero blocks of the navigation rows.
  const M3 WW = w_times(w, W);
  const M3 WC = w_times(w, C);
  const M3 WS = w_times(w, S);
  const M3 SW = times_w(S, w);
  const M3 SC = S * C;
  NavPhi F;
  F.pp = I + G * T2;
  F.pv = I * T - W * (2.0 * T2);
  F.pa = S * T2;
  F.pb = -C * T2;
  F.vp = G * T - w_times(w, G) * (2.0 * T2);
  F.vv = I - W * (2.0 * T) + (G + 4.0 * WW) * T2;
  F.va = S * T - (2.0 * WS + SW) * T2;
  F.vb = -C * T + (2.0 * WC + beta_a * C) * T2;
  F.vg = SC * T2;
  F.aa = I - W * T + WW * T2;
  F.ag = C * T - (WC + beta_g * C) * T2;
  const double phi_b = 1.0 - beta_a * T + beta_a * beta_a * T2;
  const double phi_g = 1.0 - beta_g * T + beta_g * beta_g * T2;

  // 1. P is symmetric: its column-major storage is also P row-major.
  alignas(64) double Pw[N * kW];
  for (int i = 0; i < N; ++i) {
    const double* __restrict src = P.data() + i * N;
    double* __restrict dst = Pw + i * kW;
    for (int j = 0; j < N; ++j) dst[j] = src[j];
    for (int j = N; j < kW; ++j) dst[j] = 0.0;
  }

  // 2.
  alignas(64) double X[kNav * kW];
  nav_phi_times<kW>(X, F, Pw);

  // 3. Xt = X(:, 0..14)^T, rows of width kWt.
  alignas(64) double Xt[kNavRest * kWt] = {};
  for (int i = 0; i < kNav; ++i) {
    for (int k = 0; k < kNavRest; ++k) Xt[k * kWt + i] = X[i * kW + k];
  }
  alignas(64) double Y[kNav * kWt];
  nav_phi_times<kWt>(Y, F, Xt);

  // Process noise (Qc diagonal, isotropic per block).
  const double s = cfg.process_noise_scale;
  const double qv = s * cfg.accel_vrw_psd, qa = s * cfg.gyro_arw_psd;
  const double qb = s * cfg.accel_bias.driving_psd(), qg = s * cfg.gyro_bias.driving_psd();
  const M3 CCt = C * C.transpose();

  // Navigation-navigation block: symmetrised Y plus the upper blocks of Q_d, then mirrored.
  Eigen::Matrix<double, kNav, kNav> Pnn;
  for (int i = 0; i < kNav; ++i) {
    for (int j = 0; j < kNav; ++j) Pnn(i, j) = 0.5 * (Y[i * kWt + j] + Y[j * kWt + i]);
  }
  const M3 Qpv = qv * T2 * I + (2.0 * qv * T3) * W;
  const M3 Qpa = (qa * T3) * S;
  const M3 Qva = qa * T2 * S + (qa * SW - 2.0 * qa * WS) * T3;
  Pnn.template block<3, 3>(p, p) += (2.0 * qv * T3) * I;
  Pnn.template block<3, 3>(v, v) +=
      qv * T * I + (qv * (G + G.transpose()) + 2.0 * qa * S * S.transpose() + 2.0 * qb * CCt) * T3;
  Pnn.template block<3, 3>(a, a) += qa * T * I + (2.0 * qg * T3) * CCt;
  Pnn.template block<3, 3>(p, v) += Qpv;
  Pnn.template block<3, 3>(v, p) += Qpv.transpose();
  Pnn.template block<3, 3>(p, a) += Qpa;
  Pnn.template block<3, 3>(a, p) += Qpa.transpose();
  Pnn.template block<3, 3>(v, a) += Qva;
  Pnn.template block<3, 3>(a, v) += Qva.transpose();
  // The diagonal blocks gain only symmetric terms up to rounding in G + G^T, S S^T, C C^T:
  // symmetrise them so that P stays exactly symmetric.
  for (int i = 0; i < kNav; ++i) {
    for (int j = i + 1; j < kNav; ++j) Pnn(j, i) = Pnn(i, j);
  }
  P.template topLeftCorner<kNav, kNav>() = Pnn;

  // Navigation-rest blocks: X_r Phi_rr^T plus Q_vb, Q_ag, Q_pb, Q_vg.
  Eigen::Matrix<double, kNav, N - kNav> Pnr;
  for (int i = 0; i < kNav; ++i) {
    const double* x = X + i * kW;
    for (int j = b; j < g; ++j) Pnr(i, j - kNav) = phi_b * x[j];
    for (int j = g; j < g + 3; ++j) Pnr(i, j - kNav) = phi_g * x[j];
    if constexpr (kClock) {
      Pnr(i, state::kClkBias - kNav) = x[state::kClkBias] + T * x[state::kClkDrift];
      Pnr(i, state::kClkDrift - kNav) = x[state::kClkDrift];
    }
  }
  Pnr.template block<3, 3>(v, 0) += -qb * T2 * C + (2.0 * qb * WC + 3.0 * beta_a * qb * C) * T3;
  Pnr.template block<3, 3>(a, 3) += qg * T2 * C - (qg * WC + 3.0 * beta_g * qg * C) * T3;
  Pnr.template block<3, 3>(p, 0) += -qb * T3 * C;
  Pnr.template block<3, 3>(v, 3) += (qg * T3) * SC;
  P.template topRightCorner<kNav, N - kNav>() = Pnr;
  P.template bottomLeftCorner<N - kNav, kNav>() = Pnr.transpose();

  // Rest-rest block from the old P_rr (in Pw).
  const auto old = [&](int i, int j) { return Pw[i * kW + j]; };
  const double qbb = qb * T - beta_a * qb * T * T + 4.0 * beta_a * beta_a * qb * T3;
  const double qgg = qg * T - beta_g * qg * T * T + 4.0 * beta_g * beta_g * qg * T3;
  for (int i = b; i < g + 3; ++i) {
    const double phi_i = i < g ? phi_b : phi_g;
    for (int j = i; j < g + 3; ++j) {
      const double phi_j = j < g ? phi_b : phi_g;
      // Upper triangle only, mirrored: an input symmetric only to rounding leaves exactly
      // symmetric.
      double x = phi_i * phi_j * old(i, j);
      if (i == j) x += i < g ? qbb : qgg;
      P(i, j) = P(j, i) = x;
    }
  }
  if constexpr (kClock) {
    constexpr int c = state::kClkBias, d = state::kClkDrift;
    const double sf = s * cfg.clock_sf, sg = s * cfg.clock_sg;
    for (int r = b; r < c; ++r) {
      const double phi = r < g ? phi_b : phi_g;
      const double x0 = phi * (old(r, c) + T * old(r, d));
      const double x1 = phi * old(r, d);
      P(r, c) = P(c, r) = x0;
      P(r, d) = P(d, r) = x1;
    }
    const double p00 = old(c, c), p01 = old(c, d), p11 = old(d, d);
    const double q01 = p01 + T * p11;
    P(c, c) = p00 + T * p01 + T * q01 + sf * T + 2.0 * sg * T3;
    P(c, d) = P(d, c) = q01 + sg * T2;
    P(d, d) = p11 + sg * T;
  }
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

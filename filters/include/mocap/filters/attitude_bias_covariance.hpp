// SPDX-License-Identifier: MIT
// The covariance algebra of the 7-state EKF x = [q; b] (unit quaternion, gyro bias), written for the
// structure its matrices have instead of as dense 7×7 products (filters/README.md, "Structure in the
// algebra"): the transition F = [A −G; 0 I] is identity and zero in its bias rows, and every measurement
// sees either the quaternion only (H = [H_q 0]) or the bias only (H = [0 I]). Dense transcriptions of the
// same equations live in tests/reference, which the tests compare with these to rounding. The loops over
// rows and columns are unrolled: GCC keeps them at -O2, and their counters and the round trips of the small
// matrices through the stack cost more than the arithmetic.
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace mocap::filters {

using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec7 = Eigen::Matrix<double, 7, 1>;

/// P ← F P Fᵀ + Q with F = [A −G; 0 I] and Q = diag(σ_ω² G Gᵀ, σ_b² I): the predict of eq. 15 with the
/// bias in the state. A is the quaternion transition, G = ∂(A q)/∂ω (so −G = ∂(A q)/∂b),
/// `gyro_variance` σ_ω² and `bias_variance` σ_b²·dt.
inline void predict_attitude_bias_covariance(Mat7& P, const Eigen::Matrix4d& A,
                                             const Eigen::Matrix<double, 4, 3>& G, double gyro_variance,
                                             double bias_variance) {
  // With N = A P_qb and W = G (P_bb + σ_ω² I):
  //   P_qb ← N − G P_bb = N − W + σ_ω² G
  //   P_qq ← A P_qq Aᵀ − N Gᵀ − G Nᵀ + G P_bb Gᵀ + σ_ω² G Gᵀ = ½ (Z + Zᵀ),  Z = A P_qq Aᵀ − (2N − W) Gᵀ
  // Written column by column rather than as Eigen products, which GCC does not inline at -O2.
  Eigen::Matrix<double, 4, 3> n;  // N
  Eigen::Matrix<double, 4, 3> m;  // −(2N − W)
#pragma GCC unroll 7
  for (int j = 0; j < 3; ++j) {
    const auto p_qb = P.col(4 + j).head<4>();
    n.col(j) = A.col(0) * p_qb(0) + A.col(1) * p_qb(1) + A.col(2) * p_qb(2) + A.col(3) * p_qb(3);
    const auto p_bb = P.col(4 + j).tail<3>();
    const Eigen::Vector4d w =
        G.col(0) * p_bb(0) + G.col(1) * p_bb(1) + G.col(2) * p_bb(2) + gyro_variance * G.col(j);
    m.col(j) = w - 2.0 * n.col(j);
    P.col(4 + j).head<4>() = n.col(j) - w + gyro_variance * G.col(j);
  }
  Eigen::Matrix4d a_p;  // A P_qq
#pragma GCC unroll 7
  for (int j = 0; j < 4; ++j) {
    const auto p_qq = P.col(j).head<4>();
    a_p.col(j) = A.col(0) * p_qq(0) + A.col(1) * p_qq(1) + A.col(2) * p_qq(2) + A.col(3) * p_qq(3);
  }
  Eigen::Matrix4d z;
#pragma GCC unroll 7
  for (int j = 0; j < 4; ++j) {
    // Term by term: GCC does not inline the one expression of all seven.
    Eigen::Vector4d z_j = a_p.col(0) * A(j, 0) + a_p.col(1) * A(j, 1);
    z_j += a_p.col(2) * A(j, 2) + a_p.col(3) * A(j, 3);
    z_j += m.col(0) * G(j, 0) + m.col(1) * G(j, 1) + m.col(2) * G(j, 2);
    z.col(j) = z_j;
  }
// Z is symmetric only to rounding; the updates keep the symmetry they are given.
#pragma GCC unroll 7
  for (int j = 0; j < 4; ++j) {
    P(j, j) = z(j, j);
#pragma GCC unroll 7
    for (int i = 0; i < j; ++i) P(i, j) = P(j, i) = 0.5 * (z(i, j) + z(j, i));
  }
  P.bottomLeftCorner<3, 4>() = P.topRightCorner<4, 3>().transpose();
  P.bottomRightCorner<3, 3>().diagonal().array() += bias_variance;
}

/// Whether a measurement of the quaternion may correct the bias through their covariance.
enum class BiasUpdate {
  kEstimated,  ///< the Kalman update of all 7 states
  /// The bias is a "consider" state (Schmidt): its estimate and variance stay, while the quaternion's
  /// update still accounts for it. For a gain with zero bias rows the Joseph form reduces to exactly
  /// this, so no Joseph product is needed.
  kHeld,
};

/// P ← P − V diag(1/s) Vᵀ for M scalar measurements fused one after another, V = [V_q; V_b]'s column i
/// being P Hᵀ of row i with P as rows 0..i−1 left it: the M rank-1 updates in one pass over P, and no M×M
/// inverse. The symmetric blocks are formed element by element as Σ (v_i v_j)/s, which is symmetric to the
/// last bit, and P_bq is copied from P_qb. With BiasUpdate::kHeld, K's bias rows are zero: P_bb stays.
/// Written column by column rather than as Eigen products, which GCC does not inline at -O2.
template <int M>
void subtract_fused_rows(Mat7& P, const Eigen::Matrix<double, 4, M>& v_q,
                         const Eigen::Matrix<double, 3, M>& v_b, const Eigen::Matrix<double, M, 1>& inv_s,
                         BiasUpdate bias) {
#pragma GCC unroll 7
  for (int j = 0; j < 4; ++j) {
    Eigen::Vector4d d = (v_q.col(0) * v_q(j, 0)) * inv_s(0);
#pragma GCC unroll 7
    for (int m = 1; m < M; ++m) d += (v_q.col(m) * v_q(j, m)) * inv_s(m);
    P.col(j).head<4>() -= d;
  }
#pragma GCC unroll 7
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector4d d = v_q.col(0) * (v_b(j, 0) * inv_s(0));
#pragma GCC unroll 7
    for (int m = 1; m < M; ++m) d += v_q.col(m) * (v_b(j, m) * inv_s(m));
    P.col(4 + j).head<4>() -= d;
    P.row(4 + j).head<4>() = P.col(4 + j).head<4>().transpose();
  }
  if (bias == BiasUpdate::kEstimated) {
#pragma GCC unroll 7
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d d = (v_b.col(0) * v_b(j, 0)) * inv_s(0);
#pragma GCC unroll 7
      for (int m = 1; m < M; ++m) d += (v_b.col(m) * v_b(j, m)) * inv_s(m);
      P.col(4 + j).tail<3>() -= d;
    }
  }
}

/// Update by a measurement of the quaternion alone, H = [H_q 0] (stages 1 and 2), with R = r I; returns
/// the state correction. The rows are fused one after another, which for a diagonal R is the same update
/// as all at once (eqs. 19, 23), as PX4's EKF2 fuses each axis; P itself is written once, after the last
/// row (subtract_fused_rows).
template <int M>
Vec7 update_from_attitude(Mat7& P, const Eigen::Matrix<double, M, 4>& H_q, double r,
                          const Eigen::Matrix<double, M, 1>& residual,
                          BiasUpdate bias = BiasUpdate::kEstimated) {
  // V = P Hᵀ and S = H P Hᵀ + r I of the first P (S's lower triangle).
  Eigen::Matrix<double, 4, M> v_q;
  Eigen::Matrix<double, 3, M> v_b;
  Eigen::Matrix<double, M, M> s;
#pragma GCC unroll 7
  for (int i = 0; i < M; ++i) {
    const Eigen::Vector4d h = H_q.row(i).transpose();
    v_q.col(i) = P.col(0).head<4>() * h(0) + P.col(1).head<4>() * h(1) + P.col(2).head<4>() * h(2) +
                 P.col(3).head<4>() * h(3);
#pragma GCC unroll 7
    for (int j = 0; j < 3; ++j) v_b(j, i) = P.col(4 + j).head<4>().dot(h);
#pragma GCC unroll 7
    for (int j = 0; j <= i; ++j) s(i, j) = h.dot(v_q.col(j));
    s(i, i) += r;
  }
  // Row after row: row i's s(i, i) and the later rows' s(k, i) are what P as rows 0..i−1 left it gives, so
  // that fusing row i reduces them as it reduces P, s(l, k) −= s(l, i) s(k, i) / s(i, i) (the LDLᵀ
  // factorisation of S), and the later rows' P Hᵀ and innovations with them. The chain from one row's
  // division to the next is a few scalar operations, not a product with P.
  Eigen::Matrix<double, M, 1> inv_s;
  Eigen::Matrix<double, M, 1> innovation = residual;
  Eigen::Vector4d dq = Eigen::Vector4d::Zero();
  Eigen::Vector3d db = Eigen::Vector3d::Zero();
#pragma GCC unroll 7
  for (int i = 0; i < M; ++i) {
    // One division per row: a vector divided by a scalar divides every element, and divisions are slow.
    inv_s(i) = 1.0 / s(i, i);
    const double gain = innovation(i) * inv_s(i);
#pragma GCC unroll 7
    for (int k = i + 1; k < M; ++k) {
      const double c = s(k, i) * inv_s(i);
#pragma GCC unroll 7
      for (int l = k; l < M; ++l) s(l, k) -= c * s(l, i);
      innovation(k) -= gain * s(k, i);
      v_q.col(k) -= c * v_q.col(i);
      v_b.col(k) -= c * v_b.col(i);
    }
    dq += gain * v_q.col(i);
    db += gain * v_b.col(i);
  }
  subtract_fused_rows<M>(P, v_q, v_b, inv_s, bias);
  Vec7 dx;
  dx.head<4>() = dq;
  dx.tail<3>() = bias == BiasUpdate::kEstimated ? db : Eigen::Vector3d::Zero();
  return dx;
}

/// Update by a direct measurement of the bias, H = [0 I] (the gyro at rest), with R = r I; returns the
/// state correction. As update_from_attitude, with row i's P Hᵀ the column 4 + i of P.
inline Vec7 update_from_bias(Mat7& P, double r, const Eigen::Vector3d& residual) {
  Eigen::Matrix<double, 4, 3> v_q = P.topRightCorner<4, 3>();
  Eigen::Matrix3d v_b = P.bottomRightCorner<3, 3>();
  Eigen::Vector3d inv_s;
  Vec7 dx = Vec7::Zero();
#pragma GCC unroll 7
  for (int i = 0; i < 3; ++i) {
#pragma GCC unroll 7
    for (int j = 0; j < i; ++j) {
      const double c = v_b(i, j) * inv_s(j);
      v_q.col(i) -= v_q.col(j) * c;
      v_b.col(i) -= v_b.col(j) * c;
    }
    inv_s(i) = 1.0 / (v_b(i, i) + r);
    const double gain = (residual(i) - dx(4 + i)) * inv_s(i);
    dx.head<4>() += gain * v_q.col(i);
    dx.tail<3>() += gain * v_b.col(i);
  }
  subtract_fused_rows<3>(P, v_q, v_b, inv_s, BiasUpdate::kEstimated);
  return dx;
}

}  // namespace mocap::filters

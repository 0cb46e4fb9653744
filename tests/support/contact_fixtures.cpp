#include "contact_fixtures.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>

namespace stance::testing {
namespace {

constexpr double kGravity = 9.81;

/// Fills N, S, T from per-contact Jacobians with normal +z, ŝ = x, t̂ = y.
void SetContactDirections(contact::ContactProblem& p, const std::vector<MatrixX>& J) {
  const Index nv = p.M.rows(), n = static_cast<Index>(J.size());
  p.N.resize(nv, n);
  p.S.resize(nv, n);
  p.T.resize(nv, n);
  for (Index i = 0; i < n; ++i) {
    p.S.col(i) = J[i].row(0).transpose();
    p.T.col(i) = J[i].row(1).transpose();
    p.N.col(i) = J[i].row(2).transpose();
  }
}

/// Lawson–Hanson non-negative least squares: min ‖E λ − g‖, λ ≥ 0.
VectorX Nnls(const MatrixX& E, const VectorX& g) {
  const Index k = E.cols();
  VectorX lambda = VectorX::Zero(k);
  std::vector<bool> passive(k, false);
  for (int outer = 0; outer < 3 * static_cast<int>(k) + 10; ++outer) {
    const VectorX grad = E.transpose() * (g - E * lambda);
    Index best = -1;
    double best_value = 1e-14 * (1.0 + grad.cwiseAbs().maxCoeff());
    for (Index j = 0; j < k; ++j) {
      if (!passive[j] && grad[j] > best_value) best_value = grad[j], best = j;
    }
    if (best < 0) break;
    passive[best] = true;
    for (int inner = 0; inner < 3 * static_cast<int>(k) + 10; ++inner) {
      std::vector<Index> idx;
      for (Index j = 0; j < k; ++j)
        if (passive[j]) idx.push_back(j);
      MatrixX Ep(E.rows(), static_cast<Index>(idx.size()));
      for (std::size_t j = 0; j < idx.size(); ++j) Ep.col(j) = E.col(idx[j]);
      const VectorX s = Ep.colPivHouseholderQr().solve(g);
      bool all_positive = true;
      for (Index j = 0; j < s.size(); ++j) all_positive = all_positive && s[j] > 0.0;
      if (all_positive) {
        lambda.setZero();
        for (std::size_t j = 0; j < idx.size(); ++j) lambda[idx[j]] = s[j];
        break;
      }
      double alpha = 1.0;
      for (std::size_t j = 0; j < idx.size(); ++j) {
        if (s[j] <= 0.0) alpha = std::min(alpha, lambda[idx[j]] / (lambda[idx[j]] - s[j]));
      }
      for (std::size_t j = 0; j < idx.size(); ++j) {
        lambda[idx[j]] += alpha * (s[j] - lambda[idx[j]]);
        if (lambda[idx[j]] <= 1e-15) passive[idx[j]] = false, lambda[idx[j]] = 0.0;
      }
    }
  }
  return lambda;
}

}  // namespace

PointFootRobot PointFootRobot::Quadruped(double half_length, double half_width, double height) {
  PointFootRobot robot;
  for (double sx : {1.0, -1.0})
    for (double sy : {1.0, -1.0}) robot.feet.emplace_back(sx * half_length, sy * half_width, -height);
  return robot;
}

contact::ContactProblem PointFootRobot::Problem(const Vector6& v_base) const {
  const Index n = static_cast<Index>(feet.size()), nq = 3 * n, nv = 6 + nq;
  contact::ContactProblem p;
  p.h = h;
  p.M = MatrixX::Zero(nv, nv);
  p.M.topLeftCorner<3, 3>() = base_inertia.asDiagonal();
  p.M.block<3, 3>(3, 3) = base_mass * Matrix3::Identity();
  p.f = VectorX::Zero(nv);
  p.f[5] = -base_mass * kGravity;
  std::vector<MatrixX> J;
  for (Index i = 0; i < n; ++i) {
    MatrixX Ji = MatrixX::Zero(3, nv);
    Ji.leftCols<3>() = -Skew(feet[i]);
    Ji.block<3, 3>(0, 3).setIdentity();
    Ji.block<3, 3>(0, 6 + 3 * i).setIdentity();
    p.M += leg_mass * Ji.transpose() * Ji;
    p.f += Ji.transpose() * Vector3(0, 0, -leg_mass * kGravity);
    J.push_back(Ji);
  }
  SetContactDirections(p, J);
  p.v = VectorX::Zero(nv);
  p.v.head<6>() = v_base;
  p.qdd_des = VectorX::Zero(nq);
  p.mu = VectorX::Constant(n, mu);
  return p;
}

contact::ContactProblem PointFootRobot::SwayingProblem(const Vector6& v_base, const Vector6& a_base) const {
  contact::ContactProblem p = Problem(v_base);
  for (std::size_t i = 0; i < feet.size(); ++i) {
    Eigen::Matrix<double, 3, 6> J_b;
    J_b << -Skew(feet[i]), Matrix3::Identity();
    p.v.segment<3>(6 + 3 * static_cast<Index>(i)) = -J_b * v_base;
    p.qdd_des.segment<3>(3 * static_cast<Index>(i)) = -J_b * a_base;
  }
  return p;
}

contact::ContactProblem RandomContactProblem(std::mt19937& rng, Index contacts, Index joints) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Index nv = 6 + joints;
  contact::ContactProblem p;
  p.h = 0.001;
  const double mass = 5.0 + 15.0 * u(rng);
  Matrix6 A = Matrix6::Zero();
  for (int k = 0; k < 3; ++k) A(k, k) = 0.1 + u(rng);
  A.block<3, 3>(3, 3) = mass * Matrix3::Identity();
  MatrixX B(6, joints), L(joints, joints);
  for (Index i = 0; i < 6; ++i)
    for (Index j = 0; j < joints; ++j) B(i, j) = 0.3 * g(rng);
  for (Index i = 0; i < joints; ++i)
    for (Index j = 0; j < joints; ++j) L(i, j) = 0.3 * g(rng);
  p.M.resize(nv, nv);
  p.M.topLeftCorner<6, 6>() = A;
  p.M.topRightCorner(6, joints) = B;
  p.M.bottomLeftCorner(joints, 6) = B.transpose();
  p.M.bottomRightCorner(joints, joints) =
      B.transpose() * A.inverse() * B + L * L.transpose() + 0.05 * MatrixX::Identity(joints, joints);
  p.f = VectorX::Zero(nv);
  p.f[5] = -mass * kGravity;
  for (Index j = 0; j < joints; ++j) p.f[6 + j] = g(rng);
  std::vector<MatrixX> J;
  for (Index i = 0; i < contacts; ++i) {
    const double angle = 2.0 * M_PI * (static_cast<double>(i) + 0.3 * u(rng)) / static_cast<double>(contacts);
    const double radius = 0.2 + 0.2 * u(rng);
    const Vector3 r(radius * std::cos(angle), radius * std::sin(angle), -0.3 - 0.2 * u(rng));
    MatrixX Ji = MatrixX::Zero(3, nv);
    Ji.leftCols<3>() = -Skew(r);
    Ji.block<3, 3>(0, 3).setIdentity();
    for (Index j = 0; j < joints; ++j)
      for (Index k = 0; k < 3; ++k) Ji(k, 6 + j) = 0.3 * g(rng);
    J.push_back(Ji);
  }
  SetContactDirections(p, J);
  p.v.resize(nv);
  for (Index j = 0; j < nv; ++j) p.v[j] = (j < 6 ? 0.05 : 0.2) * g(rng);
  p.qdd_des.resize(joints);
  for (Index j = 0; j < joints; ++j) p.qdd_des[j] = g(rng);
  p.mu.resize(contacts);
  for (Index i = 0; i < contacts; ++i) p.mu[i] = 0.2 + 0.8 * u(rng);
  return p;
}

double KktResidual(const contact::DenseQp& qp, const VectorX& x, double active_tolerance) {
  const Index m = qp.variables();
  const VectorX gradient = qp.H * x + qp.c;
  const VectorX slack = qp.A * x - qp.b;
  std::vector<VectorX> columns;
  for (Index i = 0; i < slack.size(); ++i) {
    if (slack[i] <= active_tolerance) columns.push_back(qp.A.row(i).transpose());
  }
  if (qp.nonnegative) {
    for (Index j = 0; j < m; ++j) {
      if (x[j] <= active_tolerance) columns.push_back(VectorX::Unit(m, j));
    }
  }
  MatrixX E(m, static_cast<Index>(columns.size()));
  for (std::size_t k = 0; k < columns.size(); ++k) E.col(static_cast<Index>(k)) = columns[k];
  const VectorX lambda = columns.empty() ? VectorX() : Nnls(E, gradient);
  const VectorX stationarity = columns.empty() ? gradient : VectorX(gradient - E * lambda);
  const double scale = 1.0 + qp.c.cwiseAbs().maxCoeff() + (qp.H * x).cwiseAbs().maxCoeff();
  return std::max(stationarity.cwiseAbs().maxCoeff() / scale, qp.MaxViolation(x));
}

}  // namespace stance::testing

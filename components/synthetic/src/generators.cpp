#include "stance/synthetic/generators.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace stance::synthetic {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Time step of the central differences of the trajectory [s]. The trajectory
/// is a few sinusoids of 0.5–1 Hz, so truncation (∝ δ²) and rounding (∝ ε/δ)
/// errors are both below 1e-9 relative.
constexpr double kDerivativeStep = 1e-4;

/// U[0, 1) from 53 random bits: the same numbers on every standard library.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : engine_(seed) {}
  double operator()(double lo, double hi) {
    const double u = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return lo + (hi - lo) * u;
  }
  MatrixX Matrix(Index rows, Index cols, double lo, double hi) {
    MatrixX m(rows, cols);
    for (Index j = 0; j < cols; ++j)
      for (Index i = 0; i < rows; ++i) m(i, j) = (*this)(lo, hi);
    return m;
  }

 private:
  std::mt19937_64 engine_;
};

/// Writes the columns of N, S, T for contact i with Jacobian J (3 × nv) and
/// world frame (n̂, ŝ, t̂).
void SetContactColumns(Index i, const MatrixX& J, const Vector3& n, const Vector3& s,
                       const Vector3& t, contact::ContactProblem& out) {
  out.N.col(i) = J.transpose() * n;
  out.S.col(i) = J.transpose() * s;
  out.T.col(i) = J.transpose() * t;
}

}  // namespace

std::vector<Vector3> ContactPoints(const Quadruped& robot, const QuadrupedState& s, int leg,
                                   const ContactLayout& layout) {
  const Vector3 foot = robot.FootPosition(s, leg);
  std::vector<Vector3> points;
  if (layout.points_per_foot <= 1) {
    points.push_back(foot);
    return points;
  }
  const int k = layout.points_per_foot;
  for (int j = 0; j < k; ++j) {
    const double a = 2.0 * kPi * j / k;
    points.push_back(foot + layout.sole_radius * Vector3(std::cos(a), std::sin(a), 0.0));
  }
  return points;
}

void FillQuadrupedProblem(const Quadruped& robot, const QuadrupedState& s,
                          const ConstVectorRef& qdd_des, const ContactLayout& layout, double h,
                          contact::ContactProblem& out) {
  const Index nv = Quadruped::nv();
  const Index n = layout.contacts();
  if (layout.points_per_foot < 1) throw std::invalid_argument("ContactLayout: points_per_foot < 1");
  if (qdd_des.size() != Quadruped::nq()) {
    throw std::invalid_argument("FillQuadrupedProblem: qdd_des: expected " +
                                std::to_string(Quadruped::nq()) + " entries, got " +
                                std::to_string(qdd_des.size()));
  }
  out.h = h;
  out.M = robot.MassMatrix(s);
  out.f = robot.GravityForce(s) - robot.VelocityProductForce(s);
  out.v = s.v;
  out.qdd_des = qdd_des;
  out.N.resize(nv, n);
  out.S.resize(nv, n);
  out.T.resize(nv, n);
  out.mu.setConstant(n, layout.mu);
  out.effort_limit.resize(0);
  Index i = 0;
  for (int leg = 0; leg < kLegs; ++leg) {
    for (const Vector3& p : ContactPoints(robot, s, leg, layout)) {
      SetContactColumns(i++, robot.ShankPointJacobian(s, leg, p), Vector3::UnitZ(),
                        Vector3::UnitX(), Vector3::UnitY(), out);
    }
  }
}

// ---------------------------------------------------------------------------
// StandingSequence

StandingSequence::StandingSequence(const SwayParameters& sway, const QuadrupedParameters& robot)
    : sway_(sway), robot_(robot) {
  if (sway_.h <= 0.0) throw std::invalid_argument("SwayParameters: h must be > 0");
  const QuadrupedParameters& p = robot_.params();
  for (int leg = 0; leg < kLegs; ++leg) {
    const double sx = leg < 2 ? 1.0 : -1.0;
    const double sy = leg % 2 == 0 ? 1.0 : -1.0;
    feet_[static_cast<std::size_t>(leg)] =
        Vector3(sx * p.hip_x, sy * (p.hip_y + p.abduction_offset), 0.0);
  }
  // Every pose of the sway must be reachable; check the extremes now rather
  // than fail in the middle of a run.
  if (sway_.frequency < 0.0) throw std::invalid_argument("SwayParameters: frequency must be >= 0");
  Vector3 q_leg;
  const int checks = sway_.frequency > 0.0 ? 400 : 1;
  for (int i = 0; i < checks; ++i) {
    const double t = sway_.frequency > 0.0 ? (2.0 / sway_.frequency) * i / checks : 0.0;
    Vector3 p_WB;
    Matrix3 R_WB;
    BasePose(t, p_WB, R_WB);
    for (int leg = 0; leg < kLegs; ++leg) {
      if (!robot_.LegInverseKinematics(p_WB, R_WB, leg, foot(leg), q_leg)) {
        throw std::invalid_argument("SwayParameters: a foot is out of reach during the sway");
      }
    }
  }
}

void StandingSequence::BasePose(double t, Vector3& p_WB, Matrix3& R_WB) const {
  const double w = 2.0 * kPi * sway_.frequency;
  const Vector3& a = sway_.amplitude;
  const Vector3& r = sway_.angle_amplitude;
  p_WB = Vector3(a.x() * std::sin(w * t), a.y() * std::cos(w * t),
                 sway_.standing_height + a.z() * std::sin(2.0 * w * t));
  const double roll = r.x() * std::sin(w * t + 0.3);
  const double pitch = r.y() * std::sin(w * t + 1.1);
  const double yaw = r.z() * std::sin(0.5 * w * t);
  R_WB = (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3::UnitX()))
             .toRotationMatrix();
}

VectorX StandingSequence::JointAngles(double t) const {
  Vector3 p_WB;
  Matrix3 R_WB;
  BasePose(t, p_WB, R_WB);
  VectorX q(Quadruped::nq());
  Vector3 q_leg;
  for (int leg = 0; leg < kLegs; ++leg) {
    if (!robot_.LegInverseKinematics(p_WB, R_WB, leg, foot(leg), q_leg)) {
      throw std::logic_error("StandingSequence: foot out of reach at t = " + std::to_string(t));
    }
    q.segment<3>(Index{kJointsPerLeg} * leg) = q_leg;
  }
  return q;
}

QuadrupedState StandingSequence::StateAt(double t) const {
  QuadrupedState s;
  BasePose(t, s.p_WB, s.R_WB);
  s.q = JointAngles(t);
  // Base velocity: ṗ analytically, ω from the rotation over ±δ.
  const double w = 2.0 * kPi * sway_.frequency;
  const Vector3& a = sway_.amplitude;
  const Vector3 pdot(a.x() * w * std::cos(w * t), -a.y() * w * std::sin(w * t),
                     2.0 * a.z() * w * std::cos(2.0 * w * t));
  Vector3 p_plus, p_minus;
  Matrix3 R_plus, R_minus;
  BasePose(t + kDerivativeStep, p_plus, R_plus);
  BasePose(t - kDerivativeStep, p_minus, R_minus);
  const Eigen::AngleAxisd delta(R_plus * R_minus.transpose());
  const Vector3 omega = delta.axis() * (delta.angle() / (2.0 * kDerivativeStep));
  s.v.setZero(Quadruped::nv());
  s.v.head<3>() = omega;
  s.v.segment<3>(3) = pdot;
  // Joint rates: the feet do not move, J_foot,b v_b + J_foot,leg q̇_leg = 0.
  for (int leg = 0; leg < kLegs; ++leg) {
    const MatrixX J = robot_.ShankPointJacobian(s, leg, robot_.FootPosition(s, leg));
    const Index c = 6 + kJointsPerLeg * leg;
    const Eigen::Matrix3d J_leg = J.block<3, 3>(0, c);
    const Vector3 rhs = -(J.leftCols<6>() * s.v.head<6>());
    s.v.segment<3>(c) = J_leg.partialPivLu().solve(rhs);
  }
  return s;
}

VectorX StandingSequence::JointRates(double t) const { return StateAt(t).v.tail(Quadruped::nq()); }

VectorX StandingSequence::DesiredAcceleration(double t, const QuadrupedState& s) const {
  const double tr = t + sway_.lookahead;
  const QuadrupedState ref = StateAt(tr);
  const VectorX qdd_ref = (JointRates(tr + kDerivativeStep) - JointRates(tr - kDerivativeStep)) /
                          (2.0 * kDerivativeStep);
  const auto qd = s.v.tail(Quadruped::nq());
  const auto qd_ref = ref.v.tail(Quadruped::nq());
  return qdd_ref + sway_.kp * (ref.q - s.q) + sway_.kd * (qd_ref - qd);
}

void StandingSequence::Fill(Index k, contact::ContactProblem& out) const {
  const double t = static_cast<double>(k) * sway_.h;
  const QuadrupedState s = StateAt(t);
  const VectorX qdd = DesiredAcceleration(t, s);
  FillQuadrupedProblem(robot_, s, qdd, sway_.layout, sway_.h, out);
}

contact::ContactProblem StandingSequence::Problem(Index k) const {
  contact::ContactProblem p;
  Fill(k, p);
  return p;
}

contact::ContactProblem StandingQuadruped(const ContactLayout& layout,
                                          const QuadrupedParameters& robot, double h) {
  SwayParameters still;
  still.ticks = 1;
  still.h = h;
  still.amplitude.setZero();
  still.angle_amplitude.setZero();
  still.layout = layout;
  const StandingSequence sequence(still, robot);
  contact::ContactProblem p;
  const QuadrupedState s = sequence.StateAt(0.0);
  FillQuadrupedProblem(sequence.robot(), s, VectorX::Zero(Quadruped::nq()), layout, h, p);
  return p;
}

// ---------------------------------------------------------------------------
// Random feasible problems

contact::ContactProblem RandomFeasibleProblem(const RandomProblemParameters& params,
                                              std::uint64_t seed) {
  if (params.nq < 0 || params.contacts < 1) {
    throw std::invalid_argument("RandomProblemParameters: need nq >= 0 and contacts >= 1");
  }
  Uniform u(seed);
  const Index nq = params.nq, nv = 6 + params.nq, n = params.contacts;
  contact::ContactProblem p;
  p.h = params.h;
  const MatrixX B = u.Matrix(nv, nv, -1.0, 1.0);
  p.M =
      params.mass * (B.transpose() * B / static_cast<double>(nv) + 0.1 * MatrixX::Identity(nv, nv));
  const MatrixX Mt = p.M.transpose();
  p.M = 0.5 * (p.M + Mt);

  p.N.resize(nv, n);
  p.S.resize(nv, n);
  p.T.resize(nv, n);
  p.mu.resize(n);
  for (Index i = 0; i < n; ++i) {
    const Vector3 r(u(-0.3, 0.3), u(-0.3, 0.3), u(-0.3, 0.0));
    const Vector3 normal = Vector3(u(-0.5, 0.5), u(-0.5, 0.5), 1.0).normalized();
    const Vector3 s = (Vector3::UnitX() - Vector3::UnitX().dot(normal) * normal).normalized();
    const Vector3 t = normal.cross(s);
    MatrixX J(3, nv);
    J.leftCols<3>() = -Skew(r);
    J.middleCols<3>(3).setIdentity();
    J.rightCols(nq) = u.Matrix(3, nq, -0.5, 0.5);
    SetContactColumns(i, J, normal, s, t, p);
    p.mu(i) = u(params.mu_min, params.mu_max);
  }
  p.f = u.Matrix(nv, 1, -1.0, 1.0);
  p.f(5) -= params.mass * 9.81;
  p.v = u.Matrix(nv, 1, -1.0, 1.0) * params.velocity_scale;
  p.qdd_des = u.Matrix(nq, 1, -1.0, 1.0);
  if (params.effort_limits) p.effort_limit.setConstant(nq, 1000.0);
  return p;
}

}  // namespace stance::synthetic

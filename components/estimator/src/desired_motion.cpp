// Posture and sway references; the feet's inverse kinematics behind the sway.
#include "stance/estimator/desired_motion.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "stance/estimator/estimator.hpp"
#include "stance/estimator/gait.hpp"
#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

namespace stance::estimator {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Foot centres (3nf) and their joint Jacobian (3nf × nq) for `robot`.
void FootKinematics(const model::Model& model, SimTK::State& s, const RobotState& robot,
                    VectorX& p, MatrixX& J) {
  model::ToSimbody(robot, s);
  model.system().realize(s, SimTK::Stage::Position);
  const Index nf = model.num_feet();
  const Index nq = model.nq();
  p.resize(3 * nf);
  J.resize(3 * nf, nq);
  SimTK::Matrix Js;
  for (Index k = 0; k < nf; ++k) {
    const model::FootDescription& foot = model.description().feet[static_cast<std::size_t>(k)];
    const SimTK::MobilizedBody& mobod = model.mobilized_body(foot.body);
    p.segment<3>(3 * k) =
        model::ToEigen(mobod.findStationLocationInGround(s, model::ToSimTK(foot.p_BC)));
    model.matter().calcStationJacobian(s, mobod.getMobilizedBodyIndex(), model::ToSimTK(foot.p_BC),
                                       Js);
    for (int r = 0; r < 3; ++r) {
      for (Index c = 0; c < nq; ++c) J(3 * k + r, c) = Js(r, static_cast<int>(6 + c));
    }
  }
}

}  // namespace

VectorX SolveFootIk(const model::Model& model, const RobotState& guess,
                    const std::vector<Vector3>& p_WC_target, double tolerance, int max_iterations) {
  const Index nf = model.num_feet();
  if (static_cast<Index>(p_WC_target.size()) != nf || guess.q.size() != model.nq()) {
    throw std::invalid_argument("SolveFootIk: expected " + std::to_string(nf) + " targets and " +
                                std::to_string(model.nq()) + " joints");
  }
  VectorX target(3 * nf);
  for (Index k = 0; k < nf; ++k)
    target.segment<3>(3 * k) = p_WC_target[static_cast<std::size_t>(k)];
  SimTK::State s = model.default_state();
  RobotState robot = guess;
  robot.v = VectorX::Zero(model.nv());
  VectorX p;
  MatrixX J;
  double error = 0.0;
  for (int it = 0; it <= max_iterations; ++it) {
    FootKinematics(model, s, robot, p, J);
    const VectorX r = target - p;
    error = r.cwiseAbs().maxCoeff();
    if (error <= tolerance) return robot.q;
    if (it == max_iterations) break;
    VectorX dq = J.completeOrthogonalDecomposition().solve(r);
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > 0.2) dq *= 0.2 / largest;  // keep Newton steps local
    robot.q += dq;
  }
  throw model::ModelError(model.description().source, "",
                          "foot inverse kinematics did not converge (residual " +
                              std::to_string(error) + " m): target out of reach?");
}

DesiredMotion DesiredMotion::Posture(const VectorX& q_stand) {
  DesiredMotion m;
  m.q_stand_ = q_stand;
  return m;
}

DesiredMotion DesiredMotion::Posture(const RobotState& nominal) {
  DesiredMotion m;
  m.q_stand_ = nominal.q;
  m.has_base_ = true;
  m.p_WB_ = nominal.p_WB;
  m.q_WB_ = nominal.q_WB.normalized();
  return m;
}

DesiredMotion DesiredMotion::Sway(const model::Model& model, const RobotState& nominal,
                                  const SwayParameters& sway) {
  if (sway.samples < 3 || sway.samples % 2 == 0) {
    throw std::invalid_argument("SwayParameters::samples must be odd and >= 3");
  }
  if (!(sway.amplitude > 0.0) || !(sway.frequency >= 0.0) || !(sway.ramp >= 0.0)) {
    throw std::invalid_argument("SwayParameters: amplitude > 0, frequency >= 0, ramp >= 0");
  }
  const Vector3 down = model.description().gravity.norm() > 0.0
                           ? Vector3(model.description().gravity.normalized())
                           : Vector3(-Vector3::UnitZ());
  Vector3 e = sway.direction - sway.direction.dot(down) * down;
  if (e.norm() < 1e-9) throw std::invalid_argument("SwayParameters::direction is vertical");
  e.normalize();

  DesiredMotion m;
  m.q_stand_ = nominal.q;
  m.has_base_ = true;
  m.p_WB_ = nominal.p_WB;
  m.q_WB_ = nominal.q_WB.normalized();
  m.sway_ = true;
  m.params_ = sway;
  m.direction_ = e;
  const int K = sway.samples;
  const int mid = K / 2;
  m.step_ = 2.0 * sway.amplitude / (K - 1);
  m.table_q_.resize(model.nq(), K);
  m.table_dq_.resize(model.nq(), K);
  const std::vector<Vector3> targets = model.FootCentres(nominal);
  SimTK::State s = model.default_state();
  VectorX p;
  MatrixX J;
  VectorX e_stack(3 * model.num_feet());
  for (Index k = 0; k < model.num_feet(); ++k) e_stack.segment<3>(3 * k) = e;
  // Solve outwards from the centre so each solve starts next to its neighbour.
  for (int side : {+1, -1}) {
    RobotState robot = nominal;
    for (int j = 0; j <= mid; ++j) {
      const int k = mid + side * j;
      const double d = -sway.amplitude + k * m.step_;
      robot.p_WB = nominal.p_WB + d * e;
      robot.q = SolveFootIk(model, robot, targets);
      FootKinematics(model, s, robot, p, J);
      m.table_q_.col(k) = robot.q;
      m.table_dq_.col(k) = -J.completeOrthogonalDecomposition().solve(e_stack);
    }
  }
  return m;
}

void DesiredMotion::Offsets(double t, double* d, double* dd, double* ddd) const {
  double s = 1.0, s1 = 0.0, s2 = 0.0;
  const double T = params_.ramp;
  if (T > 0.0) {
    const double x = std::clamp(t / T, 0.0, 1.0);
    s = x * x * (3.0 - 2.0 * x);
    if (t > 0.0 && t < T) {
      s1 = 6.0 * x * (1.0 - x) / T;
      s2 = (6.0 - 12.0 * x) / (T * T);
    }
  }
  const double A = params_.amplitude;
  const double w = 2.0 * kPi * params_.frequency;
  const double sn = std::sin(w * t), cs = std::cos(w * t);
  *d = A * s * sn;
  *dd = A * (s1 * sn + s * w * cs);
  *ddd = A * (s2 * sn + 2.0 * s1 * w * cs - s * w * w * sn);
}

double DesiredMotion::Offset(double t) const {
  if (!sway_) return 0.0;
  double d, dd, ddd;
  Offsets(t, &d, &dd, &ddd);
  return d;
}

MotionSample DesiredMotion::MakeSample() const {
  MotionSample s;
  s.q = q_stand_;
  s.qd = VectorX::Zero(nq());
  s.qdd = VectorX::Zero(nq());
  s.has_base = has_base_;
  s.p_WB = p_WB_;
  s.q_WB = q_WB_;
  return s;
}

void DesiredMotion::Evaluate(double t, MotionSample& out) const {
  const Index n = nq();
  if (out.q.size() != n) out.q.resize(n);
  if (out.qd.size() != n) out.qd.resize(n);
  if (out.qdd.size() != n) out.qdd.resize(n);
  out.has_base = has_base_;
  out.p_WB = p_WB_;
  out.q_WB = q_WB_;
  out.v_WB.setZero();
  out.a_WB.setZero();
  if (!sway_) {
    out.q = q_stand_;
    out.qd.setZero();
    out.qdd.setZero();
    return;
  }
  double d, dd, ddd;
  Offsets(t, &d, &dd, &ddd);
  out.p_WB = p_WB_ + d * direction_;
  out.v_WB = dd * direction_;
  out.a_WB = ddd * direction_;
  const int K = static_cast<int>(table_q_.cols());
  const double x = (d + params_.amplitude) / step_;
  const int k = std::clamp(static_cast<int>(std::floor(x)), 0, K - 2);
  const double u = std::clamp(x - k, 0.0, 1.0);
  const double h = step_;
  const double u2 = u * u, u3 = u2 * u;
  const auto q0 = table_q_.col(k), q1 = table_q_.col(k + 1);
  const auto m0 = table_dq_.col(k), m1 = table_dq_.col(k + 1);
  out.q = (2 * u3 - 3 * u2 + 1) * q0 + (u3 - 2 * u2 + u) * h * m0 + (-2 * u3 + 3 * u2) * q1 +
          (u3 - u2) * h * m1;
  // q'(d) into qd, q''(d) into qdd, then the chain rule.
  out.qd = ((6 * u2 - 6 * u) * q0 + (3 * u2 - 4 * u + 1) * h * m0 + (-6 * u2 + 6 * u) * q1 +
            (3 * u2 - 2 * u) * h * m1) /
           h;
  out.qdd = ((12 * u - 6) * q0 + (6 * u - 4) * h * m0 + (-12 * u + 6) * q1 + (6 * u - 2) * h * m1) /
            (h * h);
  out.qdd = out.qdd * (dd * dd) + out.qd * ddd;
  out.qd *= dd;
}

DesiredMotion::DesiredMotion(DesiredMotion&&) noexcept = default;
DesiredMotion& DesiredMotion::operator=(DesiredMotion&&) noexcept = default;
DesiredMotion::~DesiredMotion() = default;

DesiredMotion DesiredMotion::Walk(const model::Model& model, const RobotState& nominal,
                                  double ground_height, const GaitParameters& gait,
                                  const MotionCommand& command, double start) {
  DesiredMotion m = Posture(nominal);
  const Eigen::Isometry3d X_WB = [&] {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = nominal.q_WB.normalized().toRotationMatrix();
    X.translation() = nominal.p_WB;
    return X;
  }();
  std::vector<Vector3> feet_B;
  std::vector<double> touch;
  const std::vector<Vector3> centres = model.FootCentres(nominal);
  for (std::size_t k = 0; k < centres.size(); ++k) {
    feet_B.push_back(X_WB.inverse() * centres[k]);
    touch.push_back(ground_height + model.description().feet[k].radius);
  }
  m.planner_ = std::make_unique<GaitPlanner>(gait, feet_B, touch, nominal.p_WB.z(), ground_height);
  m.scheduled_ = std::make_unique<MotionCommand>(command);
  m.scheduled_time_ = start;
  m.feedback_.resize(centres.size());
  return m;
}

void DesiredMotion::Next(const RobotState& state, const std::vector<FootState>& feet,
                         MotionSample& out) {
  Evaluate(state.time, out);
  if (!planner_) return;
  if (scheduled_ && state.time >= scheduled_time_) {
    planner_->SetCommand(*scheduled_);
    scheduled_.reset();
  }
  for (std::size_t k = 0; k < feedback_.size() && k < feet.size(); ++k) {
    feedback_[k].touching = feet[k].touching;
    feedback_[k].p_WC = feet[k].p_WC;
  }
  planner_->Update(state.time, state.p_WB, state.q_WB, state.v.segment<3>(3), feedback_, out);
}

bool DesiredMotion::SetCommand(const MotionCommand& command) {
  if (!planner_) return false;
  planner_->SetCommand(command);
  scheduled_.reset();
  return true;
}

}  // namespace stance::estimator

#include "stance/synthetic/quadruped.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace stance::synthetic {
namespace {

constexpr double kPi = 3.14159265358979323846;

Matrix3 Rotation(const Vector3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// +1 for the front legs (0, 1), −1 for the hind legs.
double FrontSign(int leg) { return leg < 2 ? 1.0 : -1.0; }
/// +1 for the left legs (0, 2), −1 for the right legs.
double LeftSign(int leg) { return leg % 2 == 0 ? 1.0 : -1.0; }

/// Rotational inertia of a thin uniform rod of mass m and length L along z [kg·m²].
Matrix3 RodInertia(double m, double L) {
  return Vector3(1.0, 1.0, 0.0).asDiagonal() * (m * L * L / 12.0);
}

}  // namespace

Quadruped::Quadruped(const QuadrupedParameters& p) : params_(p) {
  Body& base = bodies_[0];
  base.mass = p.base_mass;
  base.com_C.setZero();
  const Vector3& e = p.base_size;
  base.inertia_C = Vector3(e.y() * e.y() + e.z() * e.z(), e.x() * e.x() + e.z() * e.z(),
                           e.x() * e.x() + e.y() * e.y())
                       .asDiagonal() *
                   (p.base_mass / 12.0);
  base.joint_axis_P.setZero();
  base.joint_origin_P.setZero();

  for (int leg = 0; leg < kLegs; ++leg) {
    const double sy = LeftSign(leg);
    const Vector3 lateral(0.0, sy * p.abduction_offset, 0.0);
    Body& hip = bodies_[1 + kJointsPerLeg * leg];
    hip.parent = 0;
    hip.joint = kJointsPerLeg * leg;
    hip.joint_axis_P = Vector3::UnitX();
    hip.joint_origin_P = Vector3(FrontSign(leg) * p.hip_x, sy * p.hip_y, 0.0);
    hip.mass = p.hip_mass;
    hip.com_C = lateral;
    hip.inertia_C.setZero();

    Body& thigh = bodies_[2 + kJointsPerLeg * leg];
    thigh.parent = 1 + kJointsPerLeg * leg;
    thigh.joint = kJointsPerLeg * leg + 1;
    thigh.joint_axis_P = Vector3::UnitY();
    thigh.joint_origin_P = lateral;
    thigh.mass = p.thigh_mass;
    thigh.com_C = Vector3(0.0, 0.0, -0.5 * p.thigh_length);
    thigh.inertia_C = RodInertia(p.thigh_mass, p.thigh_length);

    Body& shank = bodies_[3 + kJointsPerLeg * leg];
    shank.parent = 2 + kJointsPerLeg * leg;
    shank.joint = kJointsPerLeg * leg + 2;
    shank.joint_axis_P = Vector3::UnitY();
    shank.joint_origin_P = Vector3(0.0, 0.0, -p.thigh_length);
    shank.mass = p.shank_mass;
    shank.com_C = Vector3(0.0, 0.0, -0.5 * p.shank_length);
    shank.inertia_C = RodInertia(p.shank_mass, p.shank_length);
  }
  total_mass_ = 0.0;
  for (const Body& b : bodies_) total_mass_ += b.mass;
}

void Quadruped::ComputeFrames(const QuadrupedState& s, Frames& f) const {
  f.R[0] = s.R_WB;
  f.o[0] = s.p_WB;
  f.axis[0].setZero();
  f.omega[0] = s.v.head<3>();
  f.alpha[0].setZero();
  f.acc[0].setZero();
  for (int b = 1; b < kBodies; ++b) {
    const Body& body = bodies_[b];
    const int P = body.parent;
    const double qd = s.v(6 + body.joint);
    const Vector3 r = f.R[P] * body.joint_origin_P;
    const Vector3& wP = f.omega[P];
    f.o[b] = f.o[P] + r;
    f.axis[b] = f.R[P] * body.joint_axis_P;
    f.R[b] = f.R[P] * Rotation(body.joint_axis_P, s.q(body.joint));
    f.omega[b] = wP + f.axis[b] * qd;
    // The axis is fixed in the parent: d/dt axis = ω_P × axis.
    f.alpha[b] = f.alpha[P] + wP.cross(f.axis[b]) * qd;
    f.acc[b] = f.acc[P] + f.alpha[P].cross(r) + wP.cross(wP.cross(r));
  }
}

void Quadruped::PointJacobian(const Frames& f, const QuadrupedState& s, int body,
                              const Vector3& p_W, MatrixX& J_v, MatrixX& J_w) const {
  J_v.setZero(3, kQuadrupedNv);
  J_w.setZero(3, kQuadrupedNv);
  J_v.block<3, 3>(0, 0) = -Skew(p_W - s.p_WB);
  J_v.block<3, 3>(0, 3).setIdentity();
  J_w.block<3, 3>(0, 0).setIdentity();
  for (int b = body; b > 0; b = bodies_[b].parent) {
    const Index col = 6 + bodies_[b].joint;
    J_v.col(col) = f.axis[b].cross(p_W - f.o[b]);
    J_w.col(col) = f.axis[b];
  }
}

Vector3 Quadruped::PointBiasAcceleration(const Frames& f, int body, const Vector3& p_W) const {
  const Vector3 r = p_W - f.o[body];
  const Vector3& w = f.omega[body];
  return f.acc[body] + f.alpha[body].cross(r) + w.cross(w.cross(r));
}

Vector3 Quadruped::FootPosition(const QuadrupedState& s, int leg) const {
  Frames f;
  ComputeFrames(s, f);
  const int b = ShankBody(leg);
  return f.o[b] + f.R[b] * Vector3(0.0, 0.0, -params_.shank_length);
}

Vector3 Quadruped::CenterOfMass(const QuadrupedState& s) const {
  Frames f;
  ComputeFrames(s, f);
  Vector3 c = Vector3::Zero();
  for (int b = 0; b < kBodies; ++b) c += bodies_[b].mass * (f.o[b] + f.R[b] * bodies_[b].com_C);
  return c / total_mass_;
}

MatrixX Quadruped::ShankPointJacobian(const QuadrupedState& s, int leg, const Vector3& p_W) const {
  Frames f;
  ComputeFrames(s, f);
  MatrixX J_v, J_w;
  PointJacobian(f, s, ShankBody(leg), p_W, J_v, J_w);
  return J_v;
}

Vector3 Quadruped::ShankPointBiasAcceleration(const QuadrupedState& s, int leg,
                                              const Vector3& p_W) const {
  Frames f;
  ComputeFrames(s, f);
  return PointBiasAcceleration(f, ShankBody(leg), p_W);
}

MatrixX Quadruped::MassMatrix(const QuadrupedState& s) const {
  Frames f;
  ComputeFrames(s, f);
  MatrixX M = MatrixX::Zero(kQuadrupedNv, kQuadrupedNv);
  MatrixX J_v, J_w;
  for (int b = 0; b < kBodies; ++b) {
    const Body& body = bodies_[b];
    const Vector3 c = f.o[b] + f.R[b] * body.com_C;
    PointJacobian(f, s, b, c, J_v, J_w);
    const Matrix3 I_W = f.R[b] * body.inertia_C * f.R[b].transpose();
    M.noalias() += body.mass * J_v.transpose() * J_v;
    M.noalias() += J_w.transpose() * I_W * J_w;
  }
  // Exact symmetry (the sums above are symmetric up to rounding).
  const MatrixX Mt = M.transpose();
  M = 0.5 * (M + Mt);
  return M;
}

VectorX Quadruped::GravityForce(const QuadrupedState& s) const {
  Frames f;
  ComputeFrames(s, f);
  VectorX g = VectorX::Zero(kQuadrupedNv);
  const Vector3 gravity(0.0, 0.0, -params_.gravity);
  MatrixX J_v, J_w;
  for (int b = 0; b < kBodies; ++b) {
    const Body& body = bodies_[b];
    PointJacobian(f, s, b, f.o[b] + f.R[b] * body.com_C, J_v, J_w);
    g.noalias() += J_v.transpose() * (body.mass * gravity);
  }
  return g;
}

VectorX Quadruped::VelocityProductForce(const QuadrupedState& s) const {
  Frames f;
  ComputeFrames(s, f);
  VectorX bias = VectorX::Zero(kQuadrupedNv);
  MatrixX J_v, J_w;
  for (int b = 0; b < kBodies; ++b) {
    const Body& body = bodies_[b];
    const Vector3 c = f.o[b] + f.R[b] * body.com_C;
    PointJacobian(f, s, b, c, J_v, J_w);
    const Matrix3 I_W = f.R[b] * body.inertia_C * f.R[b].transpose();
    const Vector3& w = f.omega[b];
    const Vector3 linear = body.mass * PointBiasAcceleration(f, b, c);
    const Vector3 angular = I_W * f.alpha[b] + w.cross(I_W * w);
    bias.noalias() += J_v.transpose() * linear + J_w.transpose() * angular;
  }
  return bias;
}

bool Quadruped::LegInverseKinematics(const Vector3& p_WB, const Matrix3& R_WB, int leg,
                                     const Vector3& foot_W, Eigen::Ref<Vector3> q_leg) const {
  const QuadrupedParameters& p = params_;
  const Vector3 hip(FrontSign(leg) * p.hip_x, LeftSign(leg) * p.hip_y, 0.0);
  const Vector3 r = R_WB.transpose() * (foot_W - p_WB) - hip;  // from the abduction joint, in B
  const double d = LeftSign(leg) * p.abduction_offset;
  // Abduction: R_x(q1) (x, d, z') = r with z' < 0 (foot below the hip).
  const double radial2 = r.y() * r.y() + r.z() * r.z() - d * d;
  if (radial2 <= 0.0) return false;
  const double z_leg = -std::sqrt(radial2);
  const double q1 = std::atan2(r.z(), r.y()) - std::atan2(z_leg, d);
  // Flexion and knee: planar two-link chain in the leg plane.
  const double X = -r.x(), Y = -z_leg;
  const double L1 = p.thigh_length, L2 = p.shank_length;
  const double D = (X * X + Y * Y - L1 * L1 - L2 * L2) / (2.0 * L1 * L2);
  if (D > 1.0 || D < -1.0) return false;
  const double q3 = std::acos(D);
  const double q2 = std::atan2(X, Y) - std::atan2(L2 * std::sin(q3), L1 + L2 * std::cos(q3));
  // Wrap q1 into (−π, π].
  q_leg << std::remainder(q1, 2.0 * kPi), q2, q3;
  return true;
}

QuadrupedState Quadruped::Advance(const QuadrupedState& s, const VectorX& v, double dt) {
  QuadrupedState out = s;
  const Vector3 w = v.head<3>();
  const double rate = w.norm();
  if (rate > 0.0) out.R_WB = Rotation(w / rate, rate * dt) * s.R_WB;
  out.p_WB = s.p_WB + v.segment<3>(3) * dt;
  out.q = s.q + v.tail(kQuadrupedNq) * dt;
  return out;
}

}  // namespace stance::synthetic

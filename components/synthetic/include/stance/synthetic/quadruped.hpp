// A synthetic quadruped: a floating box with four 3-joint legs, with its exact
// joint-space inertia, gravity and velocity-product forces and analytic point
// Jacobians. No simulator: everything follows from the kinematic tree below.
//
// Frames and conventions
//  - World W: z up, gravity (0, 0, −g). The ground is the plane z = 0.
//  - Base B: a rigid box whose origin is its centre of mass; x forward, y left.
//  - Generalized velocity v (nv = 18) = [ω_WB (3), v_WB (3), q̇ (12)]: the
//    base angular velocity and the velocity of the base origin, both
//    expressed in W, then the joint rates. Joint order is leg-major,
//    (abduction, flexion, knee) per leg; legs 0 FL, 1 FR, 2 HL, 3 HR.
//  - Leg l: the abduction joint (axis B x) sits at (±hip_x, ±hip_y, 0) in B;
//    the hip link carries the flexion joint (axis y) at a lateral offset
//    ±abduction_offset; the thigh (length L1, along −z of its frame at zero
//    angle) ends at the knee (axis y); the shank (length L2) ends at the foot.
//    At q = 0 the leg hangs straight down.
//  - Bodies: base box (6×6 spatial inertia of a uniform box), hip link (point
//    mass at the flexion joint), thigh and shank (uniform thin rods).
//
// Dynamics (used by the contact problems):
//     M(q) v̇ + b(q, v) = g(q) + Σ J_iᵀ λ_i + [0; τ]
// with M = Σ_bodies (m J_cᵀ J_c + J_ωᵀ I_W J_ω), g = Σ m J_cᵀ (0, 0, −g) and
// b = Σ (m J_cᵀ J̇_c v + J_ωᵀ (I_W J̇_ω v + ω × I_W ω)) (Kane's equations with
// the base quasi-velocities above), so ContactProblem::f = g − b.
#pragma once

#include <array>

#include "stance/core/types.hpp"

namespace stance::synthetic {

inline constexpr int kLegs = 4;
inline constexpr int kJointsPerLeg = 3;
inline constexpr Index kQuadrupedNq = 12;
inline constexpr Index kQuadrupedNv = 18;

/// Geometry and mass of the robot. Defaults: an 8 kg base and 13.6 kg in all.
struct QuadrupedParameters {
  double base_mass = 8.0;               ///< [kg]
  Vector3 base_size{0.50, 0.30, 0.10};  ///< box edges along B x, y, z [m]
  double hip_x = 0.20;                  ///< abduction joints at x = ±hip_x in B [m]
  double hip_y = 0.10;                  ///< and y = ±hip_y [m]
  double abduction_offset = 0.06;       ///< abduction → flexion axis, outwards [m]
  double thigh_length = 0.20;           ///< L1 [m]
  double shank_length = 0.20;           ///< L2 [m]
  double hip_mass = 0.5;                ///< point mass at the flexion joint [kg]
  double thigh_mass = 0.6;              ///< uniform rod [kg]
  double shank_mass = 0.3;              ///< uniform rod [kg]
  double gravity = 9.81;                ///< [m/s²], along −z of W
};

/// Configuration and velocity of the robot.
struct QuadrupedState {
  Vector3 p_WB = Vector3(0.0, 0.0, 0.28);   ///< base origin in W [m]
  Matrix3 R_WB = Matrix3::Identity();       ///< base orientation (B → W)
  VectorX q = VectorX::Zero(kQuadrupedNq);  ///< joint angles [rad]
  VectorX v = VectorX::Zero(kQuadrupedNv);  ///< [ω_WB; v_WB; q̇] [rad/s, m/s]
};

/// The kinematic tree and its mass properties; const after construction, so
/// one model serves any number of states.
class Quadruped {
 public:
  explicit Quadruped(const QuadrupedParameters& params = {});

  const QuadrupedParameters& params() const { return params_; }
  double TotalMass() const { return total_mass_; }
  static constexpr Index nv() { return kQuadrupedNv; }
  static constexpr Index nq() { return kQuadrupedNq; }

  /// Foot position (end of the shank) of `leg` in W [m].
  Vector3 FootPosition(const QuadrupedState& s, int leg) const;
  /// Centre of mass of the whole robot in W [m].
  Vector3 CenterOfMass(const QuadrupedState& s) const;

  /// Station Jacobian J_WP (3 × nv) of the point of the shank of `leg` that is
  /// at p_W (world) in state s: its velocity is J_WP v [m/s].
  MatrixX ShankPointJacobian(const QuadrupedState& s, int leg, const Vector3& p_W) const;
  /// Bias acceleration J̇_WP v of that point (its acceleration when v̇ = 0) [m/s²].
  Vector3 ShankPointBiasAcceleration(const QuadrupedState& s, int leg, const Vector3& p_W) const;

  /// Joint-space inertia M (nv × nv), symmetric positive definite.
  MatrixX MassMatrix(const QuadrupedState& s) const;
  /// Gravity generalized force g (nv) [N·m, N].
  VectorX GravityForce(const QuadrupedState& s) const;
  /// Velocity-product force b (nv): Coriolis and centrifugal terms, with the
  /// sign of M v̇ + b = forces [N·m, N]. Zero when v = 0.
  VectorX VelocityProductForce(const QuadrupedState& s) const;

  /// Joint angles (3) that put the foot of `leg` at foot_W for the base pose
  /// (p_WB, R_WB), knee bent with q_knee > 0. Returns false (q_leg untouched)
  /// when the point is out of reach.
  bool LegInverseKinematics(const Vector3& p_WB, const Matrix3& R_WB, int leg,
                            const Vector3& foot_W, Eigen::Ref<Vector3> q_leg) const;

  /// The state moved along its own velocity for dt [s] (base rotation by the
  /// exponential map of ω dt in W), velocity unchanged. For finite differences.
  static QuadrupedState Advance(const QuadrupedState& s, const VectorX& v, double dt);

 private:
  static constexpr int kBodies = 1 + kLegs * kJointsPerLeg;
  /// One body of the tree; the base is body 0, leg l owns bodies 1+3l..3+3l.
  struct Body {
    int parent = -1;         ///< parent body, -1 for the base
    int joint = -1;          ///< joint index in q (0..11), -1 for the base
    Vector3 joint_axis_P;    ///< joint axis in the parent frame (unit)
    Vector3 joint_origin_P;  ///< joint origin in the parent frame [m]
    double mass = 0.0;       ///< [kg]
    Vector3 com_C;           ///< centre of mass in the body frame [m]
    Matrix3 inertia_C;       ///< rotational inertia about the COM, body frame [kg·m²]
  };
  /// Per-body world quantities for one state.
  struct Frames {
    std::array<Matrix3, kBodies> R;      ///< body → W
    std::array<Vector3, kBodies> o;      ///< body origin (= its joint origin) in W [m]
    std::array<Vector3, kBodies> axis;   ///< joint axis in W (unused for the base)
    std::array<Vector3, kBodies> omega;  ///< angular velocity [rad/s]
    std::array<Vector3, kBodies> alpha;  ///< bias angular acceleration (v̇ = 0) [rad/s²]
    std::array<Vector3, kBodies> acc;    ///< bias acceleration of the origin [m/s²]
  };

  void ComputeFrames(const QuadrupedState& s, Frames& f) const;
  /// Fills J_v (3 × nv) and J_ω (3 × nv) of point p_W fixed to `body`.
  void PointJacobian(const Frames& f, const QuadrupedState& s, int body, const Vector3& p_W,
                     MatrixX& J_v, MatrixX& J_w) const;
  Vector3 PointBiasAcceleration(const Frames& f, int body, const Vector3& p_W) const;
  static int ShankBody(int leg) { return 3 + kJointsPerLeg * leg; }

  QuadrupedParameters params_;
  std::array<Body, kBodies> bodies_;
  double total_mass_ = 0.0;
};

}  // namespace stance::synthetic

// The immutable robot model (Pinocchio's Model): a RobotDescription plus the
// Simbody multibody system built from it once (bodies and gravity, no
// contact). Per-tick scratch (a SimTK::State, matrices) lives in the users'
// workspaces, e.g. estimator::Workspace; Model's methods are const and the
// Simbody system is only ever realized on those states.
//
// Sizes: nq joints, nv = 6 + nq velocities (robot_state.hpp has the layout),
// nf feet. Joint order and all conventions: robot_description.hpp and
// simbody_builder.hpp.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "stance/core/types.hpp"
#include "stance/model/robot_description.hpp"
#include "stance/core/robot_state.hpp"

namespace SimTK {
class MultibodySystem;
class SimbodyMatterSubsystem;
class MobilizedBody;
class State;
}  // namespace SimTK

namespace stance::model {

class Model {
 public:
  /// Builds the Simbody system. Throws ModelError when the mass matrix is not
  /// positive definite at the zero configuration (e.g. a body with mass but
  /// no rotational inertia on its own joint axis).
  explicit Model(RobotDescription description);
  /// ParseUrdfFile + Model. Throws ModelError.
  static Model FromUrdfFile(const std::string& path, const LoadOptions& options = {});

  Model(Model&&) noexcept;
  Model& operator=(Model&&) noexcept;
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;
  ~Model();

  const RobotDescription& description() const { return description_; }
  const std::string& name() const { return description_.name; }
  Index nq() const { return description_.nq(); }
  Index nv() const { return description_.nv(); }
  Index num_feet() const { return static_cast<Index>(description_.feet.size()); }
  Index num_bodies() const { return static_cast<Index>(description_.bodies.size()); }
  double total_mass() const { return total_mass_; }

  const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Joint index (0..nq-1) by name; -1 when absent.
  Index JointIndex(const std::string& name) const { return description_.FindJoint(name); }

  /// Limits per joint (nq): positions [rad, m] (±inf when continuous),
  /// velocity [rad/s, m/s] and effort [N·m, N] (+inf when the URDF has none).
  const VectorX& lower_limits() const { return lower_; }
  const VectorX& upper_limits() const { return upper_; }
  const VectorX& velocity_limits() const { return velocity_limit_; }
  const VectorX& effort_limits() const { return effort_limit_; }

  /// A state with zero joints, base at the origin, level, at rest (sized).
  RobotState MakeRobotState() const;

  // --- Simbody (include "stance/model/simbody.hpp" to use these) ---
  const SimTK::MultibodySystem& system() const;
  const SimTK::SimbodyMatterSubsystem& matter() const;
  /// Mobilized body of description body b (0 = base).
  const SimTK::MobilizedBody& mobilized_body(Index body) const;
  /// The system's default state, realized through Stage::Instance: copy it to
  /// get a workspace state.
  const SimTK::State& default_state() const;

  /// Forward kinematics, allocating (configure time and tests only): foot
  /// sphere centres p_WC (nf) and the system's centre of mass p_WCom [m].
  std::vector<Vector3> FootCentres(const RobotState& state) const;
  Vector3 CentreOfMass(const RobotState& state) const;

 private:
  struct Simbody;
  RobotDescription description_;
  std::unique_ptr<Simbody> simbody_;
  std::vector<std::string> joint_names_;
  VectorX lower_, upper_, velocity_limit_, effort_limit_;
  double total_mass_ = 0.0;
};

}  // namespace stance::model

// A floating-base robot read from URDF, as plain data (no Simbody types).
//
// ParseUrdfFile / ParseUrdfString turn a URDF into bodies, joints, link
// frames and foot contact spheres:
//
//  - Bodies are the rigid groups of links that fixed joints weld together.
//    bodies[0] is the floating base (the URDF root link and everything fixed
//    to it). Every other body is the child link of one actuated joint, plus
//    the links fixed to it. Mass properties of merged links are summed; their
//    frames are kept in `frames`, so a foot link behind a fixed joint works.
//  - Joints: revolute, continuous (revolute without position limits) and
//    prismatic. joints[k] moves bodies[k + 1]. The order is a depth-first walk
//    of the URDF tree from the root, children visited in the order of their
//    joint names (the order urdfdom and Pinocchio use). That order is the
//    joint order of every stance vector: q (nq), v[6 + k], torques, limits.
//  - Massless links: a link without <inertial> (or with mass 0) is massless,
//    as the URDF spec says. Behind a fixed joint that changes nothing. A body
//    (after merging) whose total mass is zero cannot be simulated on a moving
//    joint (its mass matrix row would vanish), so it is given the mass
//    properties of a solid sphere of LoadOptions::massless_mass [kg] and
//    radius LoadOptions::massless_radius [m] centred at its frame origin, is
//    listed in RobotDescription::regularized_bodies and warned about.
//  - Inertias are checked on the bodies (after lumping), not on each link:
//    finite values and a non-negative mass per link (else ModelError naming
//    the link); positive semidefinite and the triangle inequality per body.
//    Links lighter than LoadOptions::point_mass_fraction × the robot's mass
//    (placeholder roots, sensor frames) count as point masses of their body:
//    their rotational inertia, often non-physical, is dropped (mass and COM
//    kept). A body that fails the checks is, under InertiaPolicy::kRepair,
//    given the nearest valid inertia (Frobenius norm, principal axes kept);
//    beyond LoadOptions::max_repair_change it is a ModelError. Every point
//    mass and repair is listed in RobotDescription::repairs (and warnings).
//    docs/model.md has the rules and the bound.
//  - A root link named "world" (no mass) joined to the base by a floating
//    joint is dropped: the base floats. Fixing the robot to the world, planar
//    joints and floating joints elsewhere are unsupported (ModelError).
//  - Foot contacts are spheres: either named in LoadOptions::feet (link names,
//    optional radius) or, when none are named, found automatically as the
//    collision spheres on links of terminal bodies (bodies with no children),
//    or, given only a radius, at the leaf links of the terminal bodies.
//
// Everything else in the file (visuals, meshes that do not exist, materials,
// <gazebo>, <transmission>, <sensor> frames) is ignored. Mimic joints are
// treated as independent joints, with a warning.
#pragma once

#include <Eigen/Geometry>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "stance/core/types.hpp"

namespace stance::model {

using Isometry3 = Eigen::Isometry3d;

/// Bad or unsupported input. what() names the source (file) and the element
/// (link or joint); element() returns the element alone ("joint 'LF_KFE'").
class ModelError : public std::runtime_error {
 public:
  ModelError(const std::string& source, const std::string& element, const std::string& message);
  const std::string& source() const { return source_; }
  const std::string& element() const { return element_; }

 private:
  std::string source_;
  std::string element_;
};

enum class JointType { kRevolute = 0, kContinuous = 1, kPrismatic = 2 };
const char* ToString(JointType type);

struct JointDescription {
  std::string name;
  JointType type = JointType::kRevolute;
  std::string parent_link;                 ///< URDF name of the parent link.
  std::string child_link;                  ///< URDF name of the child link (= the body's own link).
  Index parent_body = 0;                   ///< Index into RobotDescription::bodies.
  Isometry3 X_PJ = Isometry3::Identity();  ///< Joint frame J in the parent body frame P.
  Vector3 axis_J = Vector3::UnitZ();       ///< Unit joint axis in J (= child frame at q = 0).
  double lower = 0.0;                      ///< Position limit [rad or m]; -inf when continuous.
  double upper = 0.0;                      ///< Position limit [rad or m]; +inf when continuous.
  double velocity_limit = 0.0;  ///< [rad/s or m/s]; +inf when the URDF gives none (or 0).
  double effort_limit = 0.0;    ///< [N·m or N]; +inf when the URDF gives none (or 0).
};

struct BodyDescription {
  std::string link;                         ///< URDF link whose frame is the body frame B.
  double mass = 0.0;                        ///< [kg], > 0 (after regularization).
  Vector3 com_B = Vector3::Zero();          ///< Centre of mass in B [m].
  Matrix3 inertia_com_B = Matrix3::Zero();  ///< Rotational inertia about the COM, in B [kg·m²].
  bool regularized = false;                 ///< Massless body given LoadOptions' tiny sphere.
};

/// Where every URDF link sits: link frame L on body `body` at X_BL.
struct LinkFrame {
  std::string link;
  Index body = 0;
  Isometry3 X_BL = Isometry3::Identity();
};

/// A spherical foot: sphere centre C on body `body`, radius r.
struct FootDescription {
  std::string link;                ///< URDF link the sphere belongs to.
  Index body = 0;                  ///< Body carrying the link.
  Vector3 p_BC = Vector3::Zero();  ///< Sphere centre in the body frame [m].
  double radius = 0.0;             ///< [m], > 0.
};

/// Which links are feet. Empty `links`: every collision sphere on a link of a
/// terminal body; when there is none and `radius` > 0, a sphere at the origin
/// of every leaf link (no child joint) of the terminal bodies. Named links use
/// their first collision sphere (centre and radius). `radius` > 0 replaces
/// every foot's radius (the centre stays the collision sphere's, else the
/// link origin).
struct FootOptions {
  std::vector<std::string> links;
  double radius = 0.0;  ///< [m]; 0 = from the collision spheres.
  /// Sphere centre in each foot link's frame [m], replacing the collision
  /// sphere's (for feet whose link origin is not the foot, e.g. box shanks).
  std::optional<Vector3> centre;
};

/// What the import does with a body whose lumped inertia is not physical.
enum class InertiaPolicy {
  kRepair = 0,  ///< Nearest valid inertia, reported; ModelError beyond the bound.
  kStrict = 1,  ///< ModelError naming the body's link.
};
const char* ToString(InertiaPolicy policy);
/// "repair" or "strict" → *policy; false (and *policy untouched) otherwise.
bool ParseInertiaPolicy(const std::string& text, InertiaPolicy* policy);

enum class RepairKind {
  kPointMass = 0,  ///< A near-massless link's rotational inertia dropped.
  kInertia = 1,    ///< A body's non-physical inertia replaced by the nearest valid one.
};
const char* ToString(RepairKind kind);

/// One change the import made to the mass properties of the file.
struct ModelRepair {
  RepairKind kind = RepairKind::kInertia;
  std::string link;  ///< kPointMass: the light link; kInertia: the body's link.
  std::string body;  ///< Link of the body it belongs to (BodyDescription::link).
  std::string what;  ///< One line for people: what was wrong, what was done.
  /// ‖ΔI‖_F / ‖I‖_F of the body's inertia about its COM (I before the change).
  double relative_change = 0.0;
  /// max_i |Δλ_i| / max_i |λ_i|: principal moments λ before (kInertia; 0 otherwise).
  double moment_change = 0.0;
  /// ΔI: the body's inertia about its COM, in B, after minus before [kg·m²].
  Matrix3 delta_inertia_B = Matrix3::Zero();
};

/// "link 'L': what": the line in RobotDescription::warnings (and stance-stand's).
std::string ToString(const ModelRepair& repair);

struct LoadOptions {
  FootOptions feet;
  InertiaPolicy inertia_policy = InertiaPolicy::kRepair;
  /// A link with 0 < mass < point_mass_fraction × (the robot's total mass) is
  /// a point mass of its body, unless the whole body is that light.
  double point_mass_fraction = 1e-3;
  /// Bound on a repair's ModelRepair::relative_change for a body heavier than
  /// the point-mass threshold; a larger one is a ModelError.
  double max_repair_change = 0.25;
  double massless_mass = 1e-3;                 ///< [kg] given to a body with no mass at all.
  double massless_radius = 0.01;               ///< [m] radius of that body's solid-sphere inertia.
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);  ///< In the world frame [m/s²].
};

struct RobotDescription {
  std::string name;                      ///< <robot name="...">.
  std::string source;                    ///< File name (or the name given to ParseUrdfString).
  std::vector<BodyDescription> bodies;   ///< bodies[0] = floating base; parents first.
  std::vector<JointDescription> joints;  ///< joints[k] moves bodies[k + 1].
  std::vector<LinkFrame> frames;         ///< Every URDF link (except a dropped "world").
  std::vector<FootDescription> feet;     ///< Foot spheres, in the order of options or found.
  std::vector<std::string> regularized_bodies;  ///< Links of bodies given the tiny sphere.
  std::vector<ModelRepair> repairs;            ///< Point masses and inertia repairs, in body order.
  std::vector<std::string> warnings;           ///< Human-readable notes (the library never prints).
  Vector3 gravity = Vector3(0.0, 0.0, -9.81);  ///< [m/s²], world frame.

  Index nq() const { return static_cast<Index>(joints.size()); }
  Index nv() const { return 6 + nq(); }
  /// Index of the joint or link by name; -1 when absent.
  Index FindJoint(const std::string& name) const;
  const LinkFrame* FindLink(const std::string& name) const;
  double TotalMass() const;
};

/// Reads and parses `path`. Throws ModelError naming the file and element.
RobotDescription ParseUrdfFile(const std::string& path, const LoadOptions& options = {});

/// Parses URDF text; `source` names it in messages. Throws ModelError.
RobotDescription ParseUrdfString(const std::string& xml, const std::string& source,
                                 const LoadOptions& options = {});

}  // namespace stance::model

// URDF (urdfdom) → RobotDescription. See robot_description.hpp for the rules.
#include "stance/model/robot_description.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "inertia.hpp"

namespace stance::model {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The largest link mass [kg], inertia entry [kg·m²] and inertial offset [m]
// accepted: far beyond any legged robot's (a 1000 kg link 10 m long has
// about 10⁴ kg·m²), far below where summing and shifting links loses digits.
constexpr double kMaxLinkMass = 1e6;
constexpr double kMaxLinkInertia = 1e7;
constexpr double kMaxOffset = 1e3;
// The smallest non-zero link mass taken as a mass [kg], a nanogram; below it
// a mass is taken as 0, with a warning. A damaged file's 4.9e-324 kg (a
// denormal) summed to a body whose inertia Simbody found NaN; no link of a
// real robot is that light, and dummy links use 0 or about 1e-5 kg.
constexpr double kMinLinkMass = 1e-12;

/// The offset of the first byte of `text` that does not belong to a valid
/// UTF-8 sequence (overlong forms, surrogates and code points above U+10FFFF
/// included), or npos. XML is UTF-8 here; urdfdom does not check, and a name
/// that is not UTF-8 made the JSON of every report that prints it throw.
std::size_t FirstNonUtf8(const std::string& text) {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  while (i < n) {
    const unsigned c = b[i];
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the second byte's range
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + len > n || b[i + 1] < lo || b[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k) {
      if (b[i + k] < 0x80 || b[i + k] > 0xBF) return i;
    }
    i += len;
  }
  return std::string::npos;
}

std::string Compose(const std::string& source, const std::string& element,
                    const std::string& message) {
  std::string text = source.empty() ? std::string("urdf") : source;
  if (!element.empty()) text += ": " + element;
  return text + ": " + message;
}

/// Collects urdfdom's console_bridge messages while a parse runs, so that its
/// errors (which name the element) end up in the exception, not on stderr.
class CaptureOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      errors.push_back(text);
    } else if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      warnings.push_back(text);
    }
  }
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
};

std::mutex& ParseMutex() {
  static std::mutex mutex;
  return mutex;
}

bool Finite(const urdf::Vector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

class Builder {
 public:
  Builder(const urdf::ModelInterface& urdf, const std::string& source, const LoadOptions& options)
      : urdf_(urdf), source_(source), options_(options) {}

  RobotDescription Build() {
    out_.name = urdf_.getName();
    out_.source = source_;
    out_.gravity = options_.gravity;
    urdf::LinkConstSharedPtr root = urdf_.getRoot();
    if (!root) throw ModelError(source_, "", "the model has no root link");
    root = SkipWorld(root);
    NewBody(root->name);
    Visit(root, 0, Isometry3::Identity());
    FinishMasses();
    FindFeet();
    return std::move(out_);
  }

 private:
  /// One link's mass properties in its body's frame B.
  struct LinkMass {
    std::string link;
    Index body = 0;
    double m = 0.0;                 // [kg] > 0
    Vector3 c = Vector3::Zero();    // COM in B [m]
    Matrix3 I_B = Matrix3::Zero();  // about the link's COM, in B [kg·m²]
    bool physical = true;           // its own inertia passes InertiaDefect
  };

  struct MassSum {
    double m = 0.0;
    Vector3 first_moment = Vector3::Zero();    // Σ m c [kg·m]
    Matrix3 inertia_origin = Matrix3::Zero();  // about the body origin [kg·m²]
  };

  [[noreturn]] void Fail(const std::string& element, const std::string& message) const {
    throw ModelError(source_, element, message);
  }

  Isometry3 ToIsometry(const urdf::Pose& pose, const std::string& element) const {
    const urdf::Vector3& p = pose.position;
    const urdf::Rotation& r = pose.rotation;
    if (!Finite(p) || !std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z) ||
        !std::isfinite(r.w)) {
      Fail(element, "origin is not finite");
    }
    // Finite but absurd (1.8e308 from a damaged file): summing and shifting
    // the links through it overflows, and Simbody then throws on a NaN inertia.
    if (std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > kMaxOffset) {
      Fail(element, "origin is more than " + Num(kMaxOffset) + " m from its parent");
    }
    Eigen::Quaterniond quat(r.w, r.x, r.y, r.z);
    if (quat.norm() < 1e-12) Fail(element, "origin rotation is degenerate");
    quat.normalize();
    Isometry3 X = Isometry3::Identity();
    X.linear() = quat.toRotationMatrix();
    X.translation() = Vector3(p.x, p.y, p.z);
    return X;
  }

  urdf::LinkConstSharedPtr SkipWorld(const urdf::LinkConstSharedPtr& root) {
    if (root->name != "world") return root;
    if (root->inertial && root->inertial->mass > 0.0) return root;  // a real body named "world"
    if (root->child_joints.size() != 1) {
      Fail("link 'world'", "a 'world' root link must have exactly one child joint, has " +
                               std::to_string(root->child_joints.size()));
    }
    const urdf::JointConstSharedPtr& joint = root->child_joints.front();
    if (joint->type == urdf::Joint::FIXED) {
      Fail("joint '" + joint->name + "'",
           "fixes the robot to the world; stance needs a floating base (remove the 'world' link)");
    }
    if (joint->type != urdf::Joint::FLOATING) {
      Fail("joint '" + joint->name + "'",
           "joins 'world' to the robot; only a floating joint is "
           "supported there");
    }
    out_.warnings.push_back("dropped link 'world' and floating joint '" + joint->name +
                            "': the base '" + joint->child_link_name + "' floats");
    return urdf_.getLink(joint->child_link_name);
  }

  void NewBody(const std::string& link) {
    BodyDescription body;
    body.link = link;
    out_.bodies.push_back(body);
    sums_.emplace_back();
  }

  /// Checks one link's <inertial> (finite, mass >= 0) and keeps its mass
  /// properties in body coordinates; the inertia is checked on the body.
  void AddInertial(const urdf::Link& link, Index body, const Isometry3& X_BL) {
    const std::string element = "link '" + link.name + "'";
    if (!link.inertial) return;
    const urdf::Inertial& in = *link.inertial;
    if (!std::isfinite(in.mass) || in.mass < 0.0) {
      Fail(element, "mass must be finite and >= 0, got " + std::to_string(in.mass));
    }
    Matrix3 I;
    I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    if (!I.allFinite()) Fail(element, "inertia is not finite");
    // Finite but absurd values (a damaged file: 1e37 kg·m²) overflow or lose
    // every digit when the links of a body are summed and shifted, and
    // Simbody then refuses the body with an exception of its own.
    if (in.mass > kMaxLinkMass) {
      Fail(element, "mass " + Num(in.mass) + " kg is beyond " + Num(kMaxLinkMass) + " kg");
    }
    if (I.cwiseAbs().maxCoeff() > kMaxLinkInertia) {
      Fail(element, "inertia entry " + Num(I.cwiseAbs().maxCoeff()) + " kg·m² is beyond " +
                        Num(kMaxLinkInertia) + " kg·m²");
    }
    const urdf::Vector3& o = in.origin.position;
    if (std::max({std::abs(o.x), std::abs(o.y), std::abs(o.z)}) > kMaxOffset) {
      Fail(element + " <inertial>", "origin is more than " + Num(kMaxOffset) + " m from the link");
    }
    if (in.mass > 0.0 && in.mass < kMinLinkMass) {
      out_.warnings.push_back(element + ": mass " + Num(in.mass) + " kg is below " +
                              Num(kMinLinkMass) + " kg; taken as 0 (massless)");
    }
    if (in.mass < kMinLinkMass) {
      if (in.mass == 0.0 && I.norm() > 0.0) {
        out_.warnings.push_back(element + ": mass 0 with a non-zero inertia; inertia ignored");
      }
      return;
    }
    const Isometry3 X_BI = X_BL * ToIsometry(in.origin, element + " <inertial>");
    LinkMass part;
    part.link = link.name;
    part.body = body;
    part.m = in.mass;
    // Evaluated as a new matrix, as before the body checks: the same bits.
    const Matrix3 I_B = X_BI.linear() * I * X_BI.linear().transpose();
    part.c = X_BI.translation();
    if (part.c.cwiseAbs().maxCoeff() > kMaxOffset) {  // through the fixed joints to the body
      Fail(element + " <inertial>", "its centre of mass is more than " + Num(kMaxOffset) +
                                        " m from its body's frame");
    }
    part.I_B = I_B;
    Vector3 moments;
    part.physical = InertiaDefect(I, &moments).empty();
    parts_.push_back(part);
  }

  void Visit(const urdf::LinkConstSharedPtr& link, Index body, const Isometry3& X_BL) {
    out_.frames.push_back(LinkFrame{link->name, body, X_BL});
    links_[link->name] = link;
    AddInertial(*link, body, X_BL);

    std::vector<urdf::JointSharedPtr> children = link->child_joints;
    std::sort(children.begin(), children.end(),
              [](const urdf::JointSharedPtr& a, const urdf::JointSharedPtr& b) {
                return a->name < b->name;
              });
    for (const urdf::JointSharedPtr& joint : children) {
      const std::string element = "joint '" + joint->name + "'";
      const urdf::LinkConstSharedPtr child = urdf_.getLink(joint->child_link_name);
      if (!child) Fail(element, "child link '" + joint->child_link_name + "' not found");
      const Isometry3 X_BJ =
          X_BL * ToIsometry(joint->parent_to_joint_origin_transform, element + " <origin>");
      if (joint->mimic) {
        out_.warnings.push_back(element + ": <mimic> ignored; simulated as an independent joint");
      }
      switch (joint->type) {
        case urdf::Joint::FIXED:
          Visit(child, body, X_BJ);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC: {
          AddJoint(*joint, body, X_BJ);
          const Index child_body = static_cast<Index>(out_.bodies.size());
          NewBody(child->name);
          Visit(child, child_body, Isometry3::Identity());
          break;
        }
        case urdf::Joint::FLOATING:
          Fail(element,
               "floating joints are supported only between a 'world' root link and "
               "the base");
        case urdf::Joint::PLANAR:
          Fail(element, "planar joints are not supported");
        default:
          Fail(element, "joint type is unknown or unsupported");
      }
    }
  }

  void AddJoint(const urdf::Joint& joint, Index parent_body, const Isometry3& X_BJ) {
    const std::string element = "joint '" + joint.name + "'";
    JointDescription j;
    j.name = joint.name;
    j.parent_link = joint.parent_link_name;
    j.child_link = joint.child_link_name;
    j.parent_body = parent_body;
    j.X_PJ = X_BJ;
    if (!Finite(joint.axis)) Fail(element, "axis is not finite");
    const Vector3 axis(joint.axis.x, joint.axis.y, joint.axis.z);
    if (axis.norm() < 1e-9) Fail(element, "axis has zero length");
    j.axis_J = axis.normalized();
    j.type = joint.type == urdf::Joint::PRISMATIC    ? JointType::kPrismatic
             : joint.type == urdf::Joint::CONTINUOUS ? JointType::kContinuous
                                                     : JointType::kRevolute;
    j.lower = -kInf;
    j.upper = kInf;
    j.velocity_limit = kInf;
    j.effort_limit = kInf;
    if (joint.limits) {
      const urdf::JointLimits& lim = *joint.limits;
      if (!std::isfinite(lim.effort) || !std::isfinite(lim.velocity)) {
        Fail(element, "<limit> effort and velocity must be finite");
      }
      if (lim.effort > 0.0) j.effort_limit = lim.effort;
      if (lim.velocity > 0.0) j.velocity_limit = lim.velocity;
      if (j.type != JointType::kContinuous) {
        if (!std::isfinite(lim.lower) || !std::isfinite(lim.upper)) {
          Fail(element, "<limit> lower and upper must be finite");
        }
        if (lim.lower > lim.upper) {
          Fail(element, "<limit> lower (" + std::to_string(lim.lower) + ") > upper (" +
                            std::to_string(lim.upper) + ")");
        }
        if (lim.lower == lim.upper) {
          out_.warnings.push_back(element + ": lower == upper; the joint is locked by its limits");
        }
        j.lower = lim.lower;
        j.upper = lim.upper;
      }
    } else if (j.type != JointType::kContinuous) {
      Fail(element, "has no <limit> element");
    }
    if (!std::isfinite(j.effort_limit)) {
      out_.warnings.push_back(element + ": no effort limit (treated as unlimited)");
    }
    out_.joints.push_back(j);
  }

  /// Sums the links of each body (light links as point masses), then checks
  /// and, by the policy, repairs each body's inertia.
  void FinishMasses() {
    double robot_mass = 0.0;
    std::vector<double> body_mass(out_.bodies.size(), 0.0);
    for (const LinkMass& part : parts_) {
      robot_mass += part.m;
      body_mass[static_cast<std::size_t>(part.body)] += part.m;
    }
    const double light = options_.point_mass_fraction * robot_mass;
    std::vector<std::vector<const LinkMass*>> dropped(out_.bodies.size());
    for (const LinkMass& part : parts_) {
      const std::size_t b = static_cast<std::size_t>(part.body);
      const bool point = part.m < light && body_mass[b] >= light;
      const Vector3& c = part.c;
      MassSum& sum = sums_[b];
      sum.m += part.m;
      sum.first_moment += part.m * c;
      if (point) {
        sum.inertia_origin += part.m * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
        dropped[b].push_back(&part);
      } else {
        sum.inertia_origin +=
            part.I_B + part.m * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
      }
    }
    for (std::size_t b = 0; b < out_.bodies.size(); ++b) {
      BodyDescription& body = out_.bodies[b];
      const MassSum& sum = sums_[b];
      if (sum.m > 0.0) {
        body.mass = sum.m;
        body.com_B = sum.first_moment / sum.m;
        const Vector3& c = body.com_B;
        body.inertia_com_B = sum.inertia_origin -
                             sum.m * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
        body.inertia_com_B = 0.5 * (body.inertia_com_B + body.inertia_com_B.transpose()).eval();
        if (!body.com_B.allFinite() || !body.inertia_com_B.allFinite()) {
          Fail("link '" + body.link + "'", "the mass properties of the links fixed to it do not "
                                           "sum to finite numbers");
        }
        ReportPointMasses(body, dropped[b], light);
        CheckInertia(body, body_mass[b] < light);
      } else {
        body.mass = options_.massless_mass;
        body.com_B.setZero();
        body.inertia_com_B =
            Matrix3::Identity() *
            (0.4 * options_.massless_mass * options_.massless_radius * options_.massless_radius);
        body.regularized = true;
        out_.regularized_bodies.push_back(body.link);
        out_.warnings.push_back("link '" + body.link +
                                "' (with the links fixed to it) has no mass; "
                                "given " +
                                std::to_string(options_.massless_mass) + " kg");
      }
    }
  }

  void AddRepair(const ModelRepair& repair) {
    out_.repairs.push_back(repair);
    out_.warnings.push_back(ToString(repair));
  }

  /// One ModelRepair per light link whose rotational inertia was left out of `body`.
  void ReportPointMasses(const BodyDescription& body, const std::vector<const LinkMass*>& parts,
                         double light) {
    Matrix3 before = body.inertia_com_B;
    for (const LinkMass* part : parts) before += part->I_B;
    const double norm = std::max(before.norm(), std::numeric_limits<double>::min());
    for (const LinkMass* part : parts) {
      ModelRepair repair;
      repair.kind = RepairKind::kPointMass;
      repair.link = part->link;
      repair.body = body.link;
      repair.delta_inertia_B = -part->I_B;
      repair.relative_change = part->I_B.norm() / norm;
      repair.what = "near-massless (" + Num(part->m) + " kg < " + Num(light) +
                    " kg): a point mass of body '" + body.link +
                    "', its rotational inertia dropped (changes the body's by " +
                    Percent(repair.relative_change) + ")";
      AddRepair(repair);
    }
  }

  /// Links of the body of `link` whose own inertia is not physical, for messages.
  std::string Culprits(const std::string& body_link, Index body) const {
    std::string names;
    for (const LinkMass& part : parts_) {
      if (part.body != body || part.physical || part.link == body_link) continue;
      names += std::string(names.empty() ? "" : ", ") + "link '" + part.link + "'";
    }
    return names.empty() ? "" : " (lumped with " + names + ")";
  }

  /// Applies the inertia policy to a body whose mass is > 0.
  void CheckInertia(BodyDescription& body, bool light_body) {
    Vector3 moments;
    const std::string defect = InertiaDefect(body.inertia_com_B, &moments);
    if (defect.empty()) return;
    const Index index = static_cast<Index>(&body - out_.bodies.data());
    const std::string element = "link '" + body.link + "'";
    const std::string culprits = Culprits(body.link, index);
    if (options_.inertia_policy == InertiaPolicy::kStrict) {
      Fail(element, defect + culprits + "; inertia policy 'strict' (policy 'repair' would fix it)");
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3> eig(body.inertia_com_B);
    const Matrix3 V = eig.eigenvectors();
    const double largest = moments.cwiseAbs().maxCoeff();
    const double floor =
        moments(2) > 0.0 ? 1e-6 * moments(2)
                         : 0.4 * body.mass * options_.massless_radius * options_.massless_radius;
    const Vector3 repaired = NearestValidMoments(moments, floor);
    Matrix3 I = V * repaired.asDiagonal() * V.transpose();
    I = 0.5 * (I + I.transpose()).eval();
    ModelRepair repair;
    repair.kind = RepairKind::kInertia;
    repair.link = body.link;
    repair.body = body.link;
    repair.delta_inertia_B = I - body.inertia_com_B;
    repair.relative_change =
        repair.delta_inertia_B.norm() /
        std::max(body.inertia_com_B.norm(), std::numeric_limits<double>::min());
    repair.moment_change = (repaired - moments).cwiseAbs().maxCoeff() / std::max(largest, floor);
    if (!light_body && repair.relative_change > options_.max_repair_change) {
      Fail(element, defect + culprits + "; the nearest valid inertia differs by " +
                        Percent(repair.relative_change) + ", more than the repair bound (" +
                        Percent(options_.max_repair_change) + "): fix the file");
    }
    repair.what = defect + culprits + ": replaced by the nearest valid inertia (moments " +
                  Num(repaired(0)) + ", " + Num(repaired(1)) + ", " + Num(repaired(2)) +
                  " kg·m², principal axes kept), changed by " + Percent(repair.relative_change);
    body.inertia_com_B = I;
    AddRepair(repair);
  }

  /// First collision sphere of `link`: centre in the link frame and radius.
  bool FirstSphere(const urdf::Link& link, Isometry3* X_LS, double* radius) const {
    for (const urdf::CollisionSharedPtr& c : link.collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::SPHERE) continue;
      const auto& sphere = static_cast<const urdf::Sphere&>(*c->geometry);
      *X_LS = ToIsometry(c->origin, "link '" + link.name + "' <collision>");
      *radius = sphere.radius;
      return true;
    }
    return false;
  }

  void AddFoot(const LinkFrame& frame, bool named) {
    const std::string element = "link '" + frame.link + "'";
    const urdf::Link& link = *links_.at(frame.link);
    Isometry3 X_LS = Isometry3::Identity();
    double radius = 0.0;
    const bool has_sphere = FirstSphere(link, &X_LS, &radius);
    if (options_.feet.radius > 0.0) radius = options_.feet.radius;
    if (named && !has_sphere && options_.feet.radius <= 0.0) {
      Fail(element,
           "foot link has no collision sphere; give the foot radius (feet.radius in the "
           "config, stance-stand --foot-radius)");
    }
    if (!std::isfinite(radius) || radius <= 0.0) {
      Fail(element, "foot sphere radius must be > 0, got " + std::to_string(radius));
    }
    FootDescription foot;
    foot.link = frame.link;
    foot.body = frame.body;
    foot.p_BC = frame.X_BL * options_.feet.centre.value_or(X_LS.translation());
    foot.radius = radius;
    out_.feet.push_back(foot);
  }

  void FindFeet() {
    if (!options_.feet.links.empty()) {
      for (const std::string& name : options_.feet.links) {
        const LinkFrame* frame = out_.FindLink(name);
        if (frame == nullptr) Fail("link '" + name + "'", "foot link not found in the model");
        AddFoot(*frame, true);
      }
      return;
    }
    std::vector<bool> terminal(out_.bodies.size(), true);
    for (const JointDescription& j : out_.joints)
      terminal[static_cast<std::size_t>(j.parent_body)] = false;
    std::vector<const LinkFrame*> leaves;  // leaf links of terminal bodies
    for (const LinkFrame& frame : out_.frames) {
      if (!terminal[static_cast<std::size_t>(frame.body)] || frame.body == 0) continue;
      Isometry3 X;
      double r = 0.0;
      const urdf::Link& link = *links_.at(frame.link);
      if (FirstSphere(link, &X, &r)) AddFoot(frame, false);
      if (link.child_joints.empty()) leaves.push_back(&frame);
    }
    if (!out_.feet.empty()) return;
    if (options_.feet.radius > 0.0 && !leaves.empty()) {
      for (const LinkFrame* frame : leaves) AddFoot(*frame, false);
      return;
    }
    std::string names;
    for (const LinkFrame* frame : leaves) {
      names += std::string(names.empty() ? "" : ", ") + "'" + frame->link + "'";
    }
    Fail("", "no foot contacts: no collision spheres on the links of the terminal bodies" +
                 (names.empty() ? std::string(" (the model has none)")
                                : " (their leaf links: " + names + ")") +
                 "; give the feet's radius (feet.radius in the config, stance-stand --foot-radius) "
                 "to put a sphere at each leaf link's origin, or name the foot links (feet.links)");
  }

  const urdf::ModelInterface& urdf_;
  std::string source_;
  const LoadOptions& options_;
  RobotDescription out_;
  std::vector<MassSum> sums_;
  std::vector<LinkMass> parts_;  // every link with mass, in visit order
  std::map<std::string, urdf::LinkConstSharedPtr> links_;
};

}  // namespace

ModelError::ModelError(const std::string& source, const std::string& element,
                       const std::string& message)
    : std::runtime_error(Compose(source, element, message)), source_(source), element_(element) {}

const char* ToString(JointType type) {
  switch (type) {
    case JointType::kRevolute:
      return "revolute";
    case JointType::kContinuous:
      return "continuous";
    case JointType::kPrismatic:
      return "prismatic";
  }
  return "unknown";
}

const char* ToString(InertiaPolicy policy) {
  switch (policy) {
    case InertiaPolicy::kRepair:
      return "repair";
    case InertiaPolicy::kStrict:
      return "strict";
  }
  return "unknown";
}

bool ParseInertiaPolicy(const std::string& text, InertiaPolicy* policy) {
  for (const InertiaPolicy p : {InertiaPolicy::kRepair, InertiaPolicy::kStrict}) {
    if (text == ToString(p)) {
      *policy = p;
      return true;
    }
  }
  return false;
}

const char* ToString(RepairKind kind) {
  switch (kind) {
    case RepairKind::kPointMass:
      return "point_mass";
    case RepairKind::kInertia:
      return "inertia";
  }
  return "unknown";
}

std::string ToString(const ModelRepair& repair) {
  return "link '" + repair.link + "': " + repair.what;
}

Index RobotDescription::FindJoint(const std::string& joint_name) const {
  for (std::size_t k = 0; k < joints.size(); ++k) {
    if (joints[k].name == joint_name) return static_cast<Index>(k);
  }
  return -1;
}

const LinkFrame* RobotDescription::FindLink(const std::string& link_name) const {
  for (const LinkFrame& frame : frames) {
    if (frame.link == link_name) return &frame;
  }
  return nullptr;
}

double RobotDescription::TotalMass() const {
  double m = 0.0;
  for (const BodyDescription& b : bodies) m += b.mass;
  return m;
}

RobotDescription ParseUrdfString(const std::string& xml, const std::string& source,
                                 const LoadOptions& options) {
  if (!(options.massless_mass > 0.0) || !(options.massless_radius > 0.0)) {
    throw ModelError(source, "", "LoadOptions: massless_mass and massless_radius must be > 0");
  }
  if (!(options.point_mass_fraction >= 0.0 && options.point_mass_fraction < 1.0) ||
      !(options.max_repair_change >= 0.0)) {
    throw ModelError(source, "",
                     "LoadOptions: point_mass_fraction must be in [0, 1) and "
                     "max_repair_change >= 0");
  }
  if (const std::size_t at = FirstNonUtf8(xml); at != std::string::npos) {
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(xml[at]));
    throw ModelError(source, "",
                     std::string("not UTF-8 text: byte ") + byte + " at offset " + std::to_string(at));
  }
  urdf::ModelInterfaceSharedPtr urdf;
  CaptureOutput capture;
  {
    const std::lock_guard<std::mutex> lock(ParseMutex());
    const console_bridge::LogLevel level = console_bridge::getLogLevel();
    console_bridge::useOutputHandler(&capture);
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
    try {
      urdf = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      capture.errors.emplace_back(e.what());
      urdf.reset();
    }
    console_bridge::setLogLevel(level);
    console_bridge::restorePreviousOutputHandler();
  }
  if (!urdf) {
    std::string message = "not a valid URDF";
    for (const std::string& e : capture.errors) message += "; " + e;
    throw ModelError(source, "", message);
  }
  Builder builder(*urdf, source, options);
  RobotDescription description = builder.Build();
  for (const std::string& w : capture.warnings) description.warnings.push_back("urdfdom: " + w);
  return description;
}

RobotDescription ParseUrdfFile(const std::string& path, const LoadOptions& options) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw ModelError(path, "", "cannot open the file");
  std::ostringstream text;
  text << file.rdbuf();
  if (file.bad()) throw ModelError(path, "", "cannot read the file");
  return ParseUrdfString(text.str(), path, options);
}

}  // namespace stance::model

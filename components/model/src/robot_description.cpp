// URDF (urdfdom) → RobotDescription. See robot_description.hpp for the rules.
#include "stance/model/robot_description.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

namespace stance::model {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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
    if (in.mass == 0.0) {
      if (I.norm() > 0.0) {
        out_.warnings.push_back(element + ": mass 0 with a non-zero inertia; inertia ignored");
      }
      return;
    }
    const Eigen::SelfAdjointEigenSolver<Matrix3> eig(I);
    const Vector3 ev = eig.eigenvalues();  // ascending
    const double scale = std::max(ev.cwiseAbs().maxCoeff(), 1e-12);
    if (ev(0) < -1e-9 * scale) {
      Fail(element, "inertia is not positive semidefinite (smallest eigenvalue " +
                        std::to_string(ev(0)) + " kg·m²)");
    }
    if (ev(0) + ev(1) < ev(2) * (1.0 - 1e-3) - 1e-12) {
      Fail(element, "inertia violates the triangle inequality (principal moments " +
                        std::to_string(ev(0)) + ", " + std::to_string(ev(1)) + ", " +
                        std::to_string(ev(2)) + " kg·m²)");
    }
    const Isometry3 X_BI = X_BL * ToIsometry(in.origin, element + " <inertial>");
    const Vector3 c = X_BI.translation();
    const Matrix3 I_B = X_BI.linear() * I * X_BI.linear().transpose();
    MassSum& sum = sums_[static_cast<std::size_t>(body)];
    sum.m += in.mass;
    sum.first_moment += in.mass * c;
    sum.inertia_origin +=
        I_B + in.mass * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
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

  void FinishMasses() {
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
    if (named && options_.feet.radius > 0.0) radius = options_.feet.radius;
    if (named && !has_sphere && options_.feet.radius <= 0.0) {
      Fail(element, "foot link has no collision sphere; give the foot radius in the config");
    }
    if (!std::isfinite(radius) || radius <= 0.0) {
      Fail(element, "foot sphere radius must be > 0, got " + std::to_string(radius));
    }
    FootDescription foot;
    foot.link = frame.link;
    foot.body = frame.body;
    foot.p_BC = frame.X_BL * X_LS.translation();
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
    for (const LinkFrame& frame : out_.frames) {
      Isometry3 X;
      double r = 0.0;
      if (terminal[static_cast<std::size_t>(frame.body)] && frame.body != 0 &&
          FirstSphere(*links_.at(frame.link), &X, &r)) {
        AddFoot(frame, false);
      }
    }
    if (out_.feet.empty()) {
      Fail("",
           "no foot contacts: no collision spheres on the links of terminal bodies; name the "
           "foot links (and radius) in the config");
    }
  }

  const urdf::ModelInterface& urdf_;
  std::string source_;
  const LoadOptions& options_;
  RobotDescription out_;
  std::vector<MassSum> sums_;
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

// RobotDescription → Simbody mobilized bodies; RobotState ↔ SimTK::State.
#include "stance/model/simbody_builder.hpp"

#include <stdexcept>
#include <string>

namespace stance::model {
namespace {

SimTK::Rotation ToRotation(const Matrix3& R) {
  SimTK::Mat33 m;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = R(i, j);
  }
  return SimTK::Rotation(m);  // re-orthonormalizes
}

SimTK::Transform ToTransform(const Isometry3& X) {
  return SimTK::Transform(ToRotation(X.linear()), ToSimTK(X.translation()));
}

/// Simbody checks the mass properties itself and throws its own exception;
/// the description's checks should have caught the body first, so one that
/// gets here is still reported as the model's error, naming the link.
SimTK::Body::Rigid ToBody(const RobotDescription& description, const BodyDescription& body) {
  const Vector3& c = body.com_B;
  const Matrix3 I_o =
      body.inertia_com_B + body.mass * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
  try {
    const SimTK::Inertia inertia(I_o(0, 0), I_o(1, 1), I_o(2, 2), I_o(0, 1), I_o(0, 2), I_o(1, 2));
    return SimTK::Body::Rigid(SimTK::MassProperties(body.mass, ToSimTK(c), inertia));
  } catch (const SimTK::Exception::Base& e) {
    throw ModelError(description.source, "link '" + body.link + "'",
                     std::string("Simbody refused its mass properties: ") + e.getMessageText());
  }
}

}  // namespace

std::vector<SimTK::MobilizedBodyIndex> AddBodies(const RobotDescription& description,
                                                 SimTK::SimbodyMatterSubsystem& matter) {
  std::vector<SimTK::MobilizedBodyIndex> index;
  index.reserve(description.bodies.size());
  const SimTK::MobilizedBody::Free base(matter.updGround(), SimTK::Transform(),
                                        ToBody(description, description.bodies.at(0)),
                                        SimTK::Transform());
  index.push_back(base.getMobilizedBodyIndex());
  for (std::size_t k = 0; k < description.joints.size(); ++k) {
    const JointDescription& joint = description.joints[k];
    const BodyDescription& body = description.bodies.at(k + 1);
    SimTK::MobilizedBody& parent =
        matter.updMobilizedBody(index.at(static_cast<std::size_t>(joint.parent_body)));
    const bool prismatic = joint.type == JointType::kPrismatic;
    // R_a turns the mobilizer's own axis (z for Pin, x for Slider) onto the URDF axis.
    const Vector3 own_axis = prismatic ? Vector3::UnitX() : Vector3::UnitZ();
    const Matrix3 R_a =
        Eigen::Quaterniond::FromTwoVectors(own_axis, joint.axis_J).toRotationMatrix();
    Isometry3 X_JM = Isometry3::Identity();
    X_JM.linear() = R_a;
    const SimTK::Transform X_PF = ToTransform(joint.X_PJ * X_JM);
    const SimTK::Transform X_BM = ToTransform(X_JM);
    if (prismatic) {
      const SimTK::MobilizedBody::Slider m(parent, X_PF, ToBody(description, body), X_BM);
      index.push_back(m.getMobilizedBodyIndex());
    } else {
      const SimTK::MobilizedBody::Pin m(parent, X_PF, ToBody(description, body), X_BM);
      index.push_back(m.getMobilizedBodyIndex());
    }
  }
  return index;
}

void CheckLayout(const SimTK::SimbodyMatterSubsystem& matter, const SimTK::State& state,
                 const std::vector<SimTK::MobilizedBodyIndex>& bodies) {
  auto demand = [](bool ok, const std::string& what) {
    if (!ok) throw std::logic_error("stance::model::CheckLayout: " + what);
  };
  const int nq = static_cast<int>(bodies.size()) - 1;
  demand(state.getNQ() == 7 + nq,
         "expected " + std::to_string(7 + nq) + " q, got " + std::to_string(state.getNQ()));
  demand(state.getNU() == 6 + nq,
         "expected " + std::to_string(6 + nq) + " u, got " + std::to_string(state.getNU()));
  const SimTK::MobilizedBody& base = matter.getMobilizedBody(bodies[0]);
  demand(base.getFirstQIndex(state) == 0 && base.getNumQ(state) == 7, "base q");
  demand(base.getFirstUIndex(state) == 0 && base.getNumU(state) == 6, "base u");
  for (int k = 0; k < nq; ++k) {
    const SimTK::MobilizedBody& m =
        matter.getMobilizedBody(bodies[static_cast<std::size_t>(k + 1)]);
    demand(m.getFirstQIndex(state) == 7 + k && m.getNumQ(state) == 1,
           "joint " + std::to_string(k) + " q index");
    demand(m.getFirstUIndex(state) == 6 + k && m.getNumU(state) == 1,
           "joint " + std::to_string(k) + " u index");
  }
}

void ToSimbody(const RobotState& robot, SimTK::State& state) {
  const int nq = state.getNQ() - 7;
  SimTK::Vector& q = state.updQ();
  const Eigen::Quaterniond quat = robot.q_WB.normalized();
  q[0] = quat.w();
  q[1] = quat.x();
  q[2] = quat.y();
  q[3] = quat.z();
  for (int i = 0; i < 3; ++i) q[4 + i] = robot.p_WB[i];
  for (int k = 0; k < nq; ++k) q[7 + k] = robot.q[k];
  SimTK::Vector& u = state.updU();
  for (int i = 0; i < 6 + nq; ++i) u[i] = robot.v[i];
  state.setTime(robot.time);
}

void FromSimbody(const SimTK::State& state, RobotState& robot) {
  const int nq = state.getNQ() - 7;
  if (robot.q.size() != nq) robot.q.resize(nq);
  if (robot.v.size() != 6 + nq) robot.v.resize(6 + nq);
  const SimTK::Vector& q = state.getQ();
  robot.q_WB = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
  robot.p_WB = Vector3(q[4], q[5], q[6]);
  for (int k = 0; k < nq; ++k) robot.q[k] = q[7 + k];
  const SimTK::Vector& u = state.getU();
  for (int i = 0; i < 6 + nq; ++i) robot.v[i] = u[i];
  robot.time = state.getTime();
}

}  // namespace stance::model

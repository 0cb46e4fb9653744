// Model: RobotDescription + its Simbody system (bodies and gravity).
#include "stance/model/model.hpp"

#include <Eigen/Cholesky>
#include <limits>

#include "stance/model/simbody.hpp"
#include "stance/model/simbody_builder.hpp"

namespace stance::model {

struct Model::Simbody {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter;
  SimTK::GeneralForceSubsystem forces;
  SimTK::Force::Gravity gravity;
  std::vector<SimTK::MobilizedBodyIndex> bodies;
  SimTK::State state;

  explicit Simbody(const RobotDescription& d)
      : matter(system), forces(system), gravity(forces, matter, ToSimTK(d.gravity)) {
    bodies = AddBodies(d, matter);
    system.realizeTopology();
    state = system.getDefaultState();
    system.realizeModel(state);
    CheckLayout(matter, state, bodies);
    system.realize(state, SimTK::Stage::Instance);
  }
};

Model::Model(RobotDescription description) : description_(std::move(description)) {
  if (description_.bodies.empty()) {
    throw ModelError(description_.source, "", "the description has no bodies");
  }
  try {
    simbody_ = std::make_unique<Simbody>(description_);
  } catch (const SimTK::Exception::Base& e) {
    // The description's checks come first; what Simbody still refuses (an
    // inertia it finds invalid after shifting) is the model's error all the same.
    throw ModelError(description_.source, "",
                     std::string("Simbody refused the model: ") + e.getMessageText());
  }
  const Index n = nq();
  lower_.resize(n);
  upper_.resize(n);
  velocity_limit_.resize(n);
  effort_limit_.resize(n);
  for (Index k = 0; k < n; ++k) {
    const JointDescription& j = description_.joints[static_cast<std::size_t>(k)];
    joint_names_.push_back(j.name);
    lower_[k] = j.lower;
    upper_[k] = j.upper;
    velocity_limit_[k] = j.velocity_limit;
    effort_limit_[k] = j.effort_limit;
  }
  total_mass_ = description_.TotalMass();

  // The mass matrix must be positive definite (at least at q = 0).
  SimTK::State s = simbody_->state;
  ToSimbody(MakeRobotState(), s);
  simbody_->system.realize(s, SimTK::Stage::Position);
  SimTK::Matrix M;
  simbody_->matter.calcM(s, M);
  MatrixX Me(M.nrow(), M.ncol());
  for (int i = 0; i < M.nrow(); ++i) {
    for (int j = 0; j < M.ncol(); ++j) Me(i, j) = M(i, j);
  }
  const Eigen::LLT<MatrixX> llt(Me);
  if (llt.info() != Eigen::Success) {
    throw ModelError(description_.source, "",
                     "the mass matrix is not positive definite at q = 0 (a body without "
                     "rotational inertia about its own joint axis?)");
  }
}

Model Model::FromUrdfFile(const std::string& path, const LoadOptions& options) {
  return Model(ParseUrdfFile(path, options));
}

Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

RobotState Model::MakeRobotState() const {
  RobotState s;
  s.q = VectorX::Zero(nq());
  s.v = VectorX::Zero(nv());
  return s;
}

const SimTK::MultibodySystem& Model::system() const { return simbody_->system; }
const SimTK::SimbodyMatterSubsystem& Model::matter() const { return simbody_->matter; }
const SimTK::MobilizedBody& Model::mobilized_body(Index body) const {
  return simbody_->matter.getMobilizedBody(simbody_->bodies.at(static_cast<std::size_t>(body)));
}
const SimTK::State& Model::default_state() const { return simbody_->state; }

std::vector<Vector3> Model::FootCentres(const RobotState& state) const {
  SimTK::State s = simbody_->state;
  ToSimbody(state, s);
  simbody_->system.realize(s, SimTK::Stage::Position);
  std::vector<Vector3> p;
  for (const FootDescription& foot : description_.feet) {
    p.push_back(
        ToEigen(mobilized_body(foot.body).findStationLocationInGround(s, ToSimTK(foot.p_BC))));
  }
  return p;
}

Vector3 Model::CentreOfMass(const RobotState& state) const {
  SimTK::State s = simbody_->state;
  ToSimbody(state, s);
  simbody_->system.realize(s, SimTK::Stage::Position);
  return ToEigen(simbody_->matter.calcSystemMassCenterLocationInGround(s));
}

}  // namespace stance::model

// Messages ↔ library types. No allocation once the destination's sizes match.
#include "stance/bus/convert.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

namespace stance::bus {
namespace {

template <class Array>
bool AllFinite(const Array& a, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(a[i])) return false;
  }
  return true;
}

/// The largest magnitude a robot state's or contact problem's entry may
/// have. Beyond it a value is no robot's: MuJoCo takes the same bound
/// (mjMAXVAL, 1e10) as a diverged simulation. A finite 1e300 in a problem's
/// f was solved into a command at every joint's effort limit, one tick in
/// ten while a rogue owned the topic; a base height of 1e300 m in a state
/// put every foot out of contact and was answered with zero torques, one
/// tick in seven (docs/robustness.md, "Hostile samples on the bus").
constexpr double kMaxMagnitude = 1e10;

inline bool Bounded(double x) { return std::abs(x) <= kMaxMagnitude; }  // NaN fails too

template <class Array>
bool AllBounded(const Array& a, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (!Bounded(a[i])) return false;
  }
  return true;
}

/// Resizes only when the size differs (the tick's path allocates nothing).
void Fit(VectorX& v, Index n) {
  if (v.size() != n) v.resize(n);
}
void Fit(MatrixX& m, Index rows, Index cols) {
  if (m.rows() != rows || m.cols() != cols) m.resize(rows, cols);
}

}  // namespace

ConvertError ToMessage(const RobotState& state, msg::RobotState& out) {
  const Index nq = state.q.size();
  if (nq > static_cast<Index>(msg::MAX_JOINTS)) return "q: more joints than MAX_JOINTS";
  if (state.v.size() != 6 + nq) return "v: size is not 6 + nq";
  out.nq(static_cast<std::uint32_t>(nq));
  for (int i = 0; i < 3; ++i) out.p_WB()[static_cast<std::size_t>(i)] = state.p_WB[i];
  out.q_WB() = {state.q_WB.w(), state.q_WB.x(), state.q_WB.y(), state.q_WB.z()};
  CopyOut(state.q, out.q());
  CopyOut(state.v, out.v());
  return nullptr;
}

ConvertError FromMessage(const msg::RobotState& in, Index nq, RobotState& state) {
  if (static_cast<Index>(in.nq()) != nq) return "nq: the state's joint count is not the model's";
  const std::size_t n = static_cast<std::size_t>(nq);
  if (!AllBounded(in.p_WB(), 3) || !AllFinite(in.q_WB(), 4) || !AllBounded(in.q(), n) ||
      !AllBounded(in.v(), n + 6)) {
    return "state: entry not finite or beyond 1e10";
  }
  state.time = in.header().sim_time();
  state.p_WB = Vector3(in.p_WB()[0], in.p_WB()[1], in.p_WB()[2]);
  state.q_WB = Eigen::Quaterniond(in.q_WB()[0], in.q_WB()[1], in.q_WB()[2], in.q_WB()[3]);
  const double norm = state.q_WB.norm();
  if (std::abs(norm - 1.0) > 1e-6) return "q_WB: not a unit quaternion";
  Fit(state.q, nq);
  Fit(state.v, nq + 6);
  for (Index i = 0; i < nq; ++i) state.q[i] = in.q()[static_cast<std::size_t>(i)];
  for (Index i = 0; i < nq + 6; ++i) state.v[i] = in.v()[static_cast<std::size_t>(i)];
  return nullptr;
}

ConvertError JointsFromMessage(const msg::RobotState& in, Index nq, double* q, double* qd) {
  if (static_cast<Index>(in.nq()) != nq) return "robot_state: nq is not the robot's";
  for (std::size_t j = 0; j < static_cast<std::size_t>(nq); ++j) {
    if (!Bounded(in.q()[j]) || !Bounded(in.v()[6 + j])) {
      return "robot_state: q or v not finite or beyond 1e10";
    }
  }
  for (std::size_t j = 0; j < static_cast<std::size_t>(nq); ++j) {
    q[j] = in.q()[j];
    qd[j] = in.v()[6 + j];
  }
  return nullptr;
}

ConvertError ToMessage(const contact::ContactProblem& p, const std::vector<Index>& foot,
                       msg::ContactProblem& out) {
  const Index nv = p.nv(), n = p.contacts();
  if (nv > static_cast<Index>(msg::MAX_DOF)) return "nv: more than MAX_DOF";
  if (n > static_cast<Index>(msg::MAX_CONTACTS)) return "n: more contacts than MAX_CONTACTS";
  out.nv(static_cast<std::uint32_t>(nv));
  out.n_contacts(static_cast<std::uint32_t>(n));
  out.h(p.h);
  for (Index r = 0; r < nv; ++r) {
    for (Index c = 0; c < nv; ++c) out.M()[static_cast<std::size_t>(r * nv + c)] = p.M(r, c);
  }
  CopyOut(p.f, out.f());
  CopyOut(p.v, out.v());
  CopyOut(p.qdd_des, out.qdd_des());
  for (Index i = 0; i < n; ++i) {
    for (Index r = 0; r < nv; ++r) {
      const std::size_t k = static_cast<std::size_t>(i * nv + r);
      out.N()[k] = p.N(r, i);
      out.S()[k] = p.S(r, i);
      out.T()[k] = p.T(r, i);
    }
  }
  for (std::size_t k = static_cast<std::size_t>(n * nv); k < msg::MAX_DIRECTIONS; ++k) {
    out.N()[k] = out.S()[k] = out.T()[k] = 0.0;
  }
  CopyOut(p.mu, out.mu());
  out.has_effort_limit(p.effort_limit.size() > 0 ? 1u : 0u);
  CopyOut(p.effort_limit, out.effort_limit());
  for (std::size_t i = 0; i < msg::MAX_CONTACTS; ++i) {
    out.foot()[i] = i < foot.size() ? static_cast<std::uint32_t>(foot[i]) : 0u;
  }
  out.has_base_velocity_des(p.base_velocity_des.size() == 6 ? 1u : 0u);
  CopyOut(p.base_velocity_des, out.base_velocity_des());
  return nullptr;
}

ConvertError FromMessage(const msg::ContactProblem& in, contact::ContactProblem& p) {
  const Index nv = in.nv(), n = in.n_contacts();
  if (nv < 6 || nv > static_cast<Index>(msg::MAX_DOF)) return "nv: outside 6..MAX_DOF";
  if (n > static_cast<Index>(msg::MAX_CONTACTS)) return "n_contacts: more than MAX_CONTACTS";
  const Index nq = nv - 6;
  const std::size_t unv = static_cast<std::size_t>(nv), un = static_cast<std::size_t>(n);
  if (!std::isfinite(in.h()) || in.h() <= 0.0) return "h: not a positive number";
  if (!AllBounded(in.M(), unv * unv)) return "M: entry not finite or beyond 1e10";
  {
    // A mass matrix is symmetric; an asymmetric one is not a robot's (the
    // solvers read one triangle of some blocks and all of others).
    double largest = 0.0, asymmetry = 0.0;
    for (std::size_t r = 0; r < unv; ++r) {
      for (std::size_t c = 0; c < unv; ++c) {
        largest = std::max(largest, std::abs(in.M()[r * unv + c]));
        if (c > r) {
          asymmetry = std::max(asymmetry, std::abs(in.M()[r * unv + c] - in.M()[c * unv + r]));
        }
      }
    }
    if (asymmetry > 1e-9 * (1.0 + largest)) return "M: not symmetric";
  }
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    if (!(in.mu()[i] >= 0.0)) return "mu: negative or not a number";
  }
  if (!AllBounded(in.f(), unv)) return "f: entry not finite or beyond 1e10";
  if (!AllBounded(in.v(), unv)) return "v: entry not finite or beyond 1e10";
  if (!AllBounded(in.qdd_des(), unv - 6)) return "qdd_des: entry not finite or beyond 1e10";
  if (!AllBounded(in.N(), unv * un) || !AllBounded(in.S(), unv * un) ||
      !AllBounded(in.T(), unv * un)) {
    return "N/S/T: entry not finite or beyond 1e10";
  }
  if (!AllBounded(in.mu(), un)) return "mu: entry not finite or beyond 1e10";
  p.h = in.h();
  Fit(p.M, nv, nv);
  for (Index r = 0; r < nv; ++r) {
    for (Index c = 0; c < nv; ++c) p.M(r, c) = in.M()[static_cast<std::size_t>(r * nv + c)];
  }
  Fit(p.f, nv);
  Fit(p.v, nv);
  Fit(p.qdd_des, nq);
  for (Index r = 0; r < nv; ++r) {
    p.f[r] = in.f()[static_cast<std::size_t>(r)];
    p.v[r] = in.v()[static_cast<std::size_t>(r)];
  }
  for (Index j = 0; j < nq; ++j) p.qdd_des[j] = in.qdd_des()[static_cast<std::size_t>(j)];
  Fit(p.N, nv, n);
  Fit(p.S, nv, n);
  Fit(p.T, nv, n);
  Fit(p.mu, n);
  for (Index i = 0; i < n; ++i) {
    for (Index r = 0; r < nv; ++r) {
      const std::size_t k = static_cast<std::size_t>(i * nv + r);
      p.N(r, i) = in.N()[k];
      p.S(r, i) = in.S()[k];
      p.T(r, i) = in.T()[k];
    }
    p.mu[i] = in.mu()[static_cast<std::size_t>(i)];
  }
  if (in.has_effort_limit() != 0) {
    if (!AllFinite(in.effort_limit(), unv - 6)) return "effort_limit: non-finite entry";
    Fit(p.effort_limit, nq);
    for (Index j = 0; j < nq; ++j) p.effort_limit[j] = in.effort_limit()[static_cast<std::size_t>(j)];
  } else {
    Fit(p.effort_limit, 0);
  }
  if (in.has_base_velocity_des() != 0) {
    if (!AllBounded(in.base_velocity_des(), 6)) return "base_velocity_des: entry not finite or beyond 1e10";
    Fit(p.base_velocity_des, 6);
    for (Index r = 0; r < 6; ++r) p.base_velocity_des[r] = in.base_velocity_des()[static_cast<std::size_t>(r)];
  } else {
    Fit(p.base_velocity_des, 0);
  }
  return nullptr;
}

namespace {
template <class Result>
void SolutionCommon(const Result& r, msg::ContactSolution& out) {
  out.n_contacts(static_cast<std::uint32_t>(r.z.size() / 5));
  out.nq(static_cast<std::uint32_t>(r.x.size()));
  out.lcp_status(static_cast<std::uint32_t>(r.lcp.status));
  out.pivots(r.lcp.pivots);
  // A result larger than the message can hold cannot be sent: report it as bad input.
  if (r.z.size() > static_cast<Index>(msg::MAX_IMPULSES) ||
      r.x.size() > static_cast<Index>(msg::MAX_JOINTS)) {
    out.status(static_cast<std::uint32_t>(contact::PhaseStatus::kBadInput));
    out.n_contacts(0);
    out.nq(0);
    out.z().fill(0.0);
    out.x().fill(0.0);
    return;
  }
  CopyOut(r.z, out.z());
  CopyOut(r.x, out.x());
  out.max_violation(r.max_violation);
  out.solve_seconds(r.seconds);
  out.torque_norm(r.x.norm());
}
}  // namespace

void ToMessage(const contact::Phase1Result& r, msg::ContactSolution& out) {
  out.phase(1);
  out.status(static_cast<std::uint32_t>(r.status));
  out.failure(0);
  out.objective(r.objective);
  out.kappa(r.kappa);
  SolutionCommon(r, out);
}

void ToMessage(const contact::Phase2Result& r, msg::ContactSolution& out) {
  out.phase(2);
  out.status(static_cast<std::uint32_t>(r.status));
  out.failure(static_cast<std::uint32_t>(r.failure));
  out.objective(r.objective);
  out.kappa(0.0);
  SolutionCommon(r, out);
}

ConvertError FromMessage(const msg::ContactSolution& in, contact::Phase1Result& r) {
  if (in.phase() != 1) return "phase: not a Phase I solution";
  if (in.n_contacts() > msg::MAX_CONTACTS || in.nq() > msg::MAX_JOINTS) return "n_contacts/nq: above capacity";
  const Index m = 5 * static_cast<Index>(in.n_contacts()), nq = in.nq();
  if (!AllFinite(in.z(), static_cast<std::size_t>(m)) ||
      !AllFinite(in.x(), static_cast<std::size_t>(nq))) {
    return "z/x: non-finite entry";
  }
  r.status = static_cast<contact::PhaseStatus>(in.status());
  r.lcp.status = static_cast<lcp::LcpStatus>(in.lcp_status());
  r.lcp.pivots = in.pivots();
  r.objective = in.objective();
  r.kappa = in.kappa();
  r.max_violation = in.max_violation();
  r.seconds = in.solve_seconds();
  Fit(r.z, m);
  Fit(r.x, nq);
  for (Index i = 0; i < m; ++i) r.z[i] = in.z()[static_cast<std::size_t>(i)];
  for (Index j = 0; j < nq; ++j) r.x[j] = in.x()[static_cast<std::size_t>(j)];
  return nullptr;
}

bool CopyTorques(const msg::ContactSolution& in, Index nq, double* x) {
  bool finite = true;
  for (std::size_t j = 0; j < static_cast<std::size_t>(nq); ++j) {
    x[j] = in.x()[j];
    finite = finite && std::isfinite(x[j]);
  }
  return finite;
}

void ToMessage(const MotionCommand& c, msg::MotionCommand& out) {
  out.gait(static_cast<std::uint32_t>(c.gait));
  out.forward_speed(c.forward_speed);
  out.lateral_speed(c.lateral_speed);
  out.yaw_rate(c.yaw_rate);
  out.base_height(c.base_height);
  out.roll(c.roll);
  out.pitch(c.pitch);
}

ConvertError FromMessage(const msg::MotionCommand& in, MotionCommand& c) {
  bool known = false;
  for (const auto& [name, gait] : GaitNames()) {
    known = known || static_cast<std::uint32_t>(gait) == in.gait();
  }
  if (!known) return "gait: not a known gait (0 stand, 1 crawl, 2 trot)";
  if (!std::isfinite(in.forward_speed())) return "forward_speed: not a finite number";
  if (!std::isfinite(in.lateral_speed())) return "lateral_speed: not a finite number";
  if (!std::isfinite(in.yaw_rate())) return "yaw_rate: not a finite number";
  if (!std::isfinite(in.base_height())) return "base_height: not a finite number";
  if (!std::isfinite(in.roll())) return "roll: not a finite number";
  if (!std::isfinite(in.pitch())) return "pitch: not a finite number";
  c.gait = static_cast<Gait>(in.gait());
  c.forward_speed = in.forward_speed();
  c.lateral_speed = in.lateral_speed();
  c.yaw_rate = in.yaw_rate();
  c.base_height = in.base_height();
  c.roll = in.roll();
  c.pitch = in.pitch();
  return nullptr;
}

}  // namespace stance::bus

// idl/stance.idl writes array sizes as numbers (fastddsgen 2.3 cannot use
// constants there); they must equal the capacities the constants name.
#define STANCE_CAPACITY(Type, field, scalar, capacity)                                      \
  static_assert(sizeof(std::declval<stance::msg::Type&>().field()) / sizeof(scalar) == \
                    (capacity),                                                         \
                #Type "." #field " must hold " #capacity)
STANCE_CAPACITY(TickHeader, received_ns, std::int64_t, stance::msg::STAGE_COUNT);
STANCE_CAPACITY(TickHeader, instance, std::uint32_t, stance::msg::STAGE_COUNT);
STANCE_CAPACITY(RobotState, q, double, stance::msg::MAX_JOINTS);
STANCE_CAPACITY(RobotState, v, double, stance::msg::MAX_DOF);
STANCE_CAPACITY(RobotState, foot_force, double, 3 * stance::msg::MAX_FEET);
STANCE_CAPACITY(RobotState, foot_touching, std::uint8_t, stance::msg::MAX_FEET);
STANCE_CAPACITY(ContactProblem, M, double, stance::msg::MAX_DOF * stance::msg::MAX_DOF);
STANCE_CAPACITY(ContactProblem, N, double, stance::msg::MAX_DOF * stance::msg::MAX_CONTACTS);
STANCE_CAPACITY(ContactProblem, qdd_des, double, stance::msg::MAX_JOINTS);
STANCE_CAPACITY(ContactProblem, mu, double, stance::msg::MAX_CONTACTS);
STANCE_CAPACITY(ContactProblem, base_velocity_des, double, 6);
STANCE_CAPACITY(ContactSolution, z, double, 5 * stance::msg::MAX_CONTACTS);
STANCE_CAPACITY(ContactSolution, x, double, stance::msg::MAX_JOINTS);
STANCE_CAPACITY(JointCommand, tau, double, stance::msg::MAX_JOINTS);
#undef STANCE_CAPACITY

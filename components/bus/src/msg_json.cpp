#include "stance/bus/msg_json.hpp"

#include <algorithm>
#include <array>
#include <string>

namespace stance::bus {
namespace {

/// The first `count` entries of a fixed array (count clamped to its size).
template <class T, std::size_t N>
nlohmann::json Head(const std::array<T, N>& a, std::size_t count) {
  nlohmann::json out = nlohmann::json::array();
  for (std::size_t i = 0; i < std::min(count, N); ++i) out.push_back(a[i]);
  return out;
}

}  // namespace

nlohmann::json ToJson(const msg::TickHeader& h) {
  return {{"tick", h.tick()},
          {"sim_time", h.sim_time()},
          {"received_ns", h.received_ns()},
          {"published_ns", h.published_ns()},
          {"instance", h.instance()}};
}

nlohmann::json ToJson(const msg::RobotState& s) {
  const std::size_t nq = s.nq(), nf = s.nf();
  return {{"header", ToJson(s.header())},  {"nq", nq},
          {"nf", nf},                      {"timing", s.timing()},
          {"step_status", s.step_status()}, {"p_WB", s.p_WB()},
          {"q_WB", s.q_WB()},              {"q", Head(s.q(), nq)},
          {"v", Head(s.v(), 6 + nq)},      {"foot_force", Head(s.foot_force(), 3 * nf)},
          {"foot_touching", Head(s.foot_touching(), nf)},
          {"foot_slipping", Head(s.foot_slipping(), nf)}};
}

nlohmann::json ToJson(const msg::ContactProblem& p) {
  const std::size_t nv = p.nv(), n = p.n_contacts(), nq = nv >= 6 ? nv - 6 : 0;
  return {{"header", ToJson(p.header())},
          {"status", p.status()},
          {"nv", nv},
          {"n_contacts", n},
          {"contact_set_changed", p.contact_set_changed()},
          {"h", p.h()},
          {"M", Head(p.M(), nv * nv)},
          {"f", Head(p.f(), nv)},
          {"v", Head(p.v(), nv)},
          {"qdd_des", Head(p.qdd_des(), nq)},
          {"N", Head(p.N(), nv * n)},
          {"S", Head(p.S(), nv * n)},
          {"T", Head(p.T(), nv * n)},
          {"mu", Head(p.mu(), n)},
          {"has_effort_limit", p.has_effort_limit()},
          {"effort_limit", Head(p.effort_limit(), p.has_effort_limit() != 0 ? nq : 0)},
          {"foot", Head(p.foot(), n)},
          {"has_base_velocity_des", p.has_base_velocity_des()},
          {"base_velocity_des", Head(p.base_velocity_des(), p.has_base_velocity_des() != 0 ? 6 : 0)}};
}

nlohmann::json ToJson(const msg::ContactSolution& s) {
  return {{"header", ToJson(s.header())},
          {"phase", s.phase()},
          {"status", s.status()},
          {"failure", s.failure()},
          {"lcp_status", s.lcp_status()},
          {"pivots", s.pivots()},
          {"nq", s.nq()},
          {"n_contacts", s.n_contacts()},
          {"z", Head(s.z(), 5 * static_cast<std::size_t>(s.n_contacts()))},
          {"x", Head(s.x(), s.nq())},
          {"objective", s.objective()},
          {"kappa", s.kappa()},
          {"torque_norm", s.torque_norm()},
          {"max_violation", s.max_violation()},
          {"solve_seconds", s.solve_seconds()}};
}

nlohmann::json ToJson(const msg::JointCommand& c) {
  return {{"header", ToJson(c.header())},
          {"mode", c.mode()},
          {"reason", c.reason()},
          {"nq", c.nq()},
          {"saturated", c.saturated()},
          {"phase1_status", c.phase1_status()},
          {"phase2_status", c.phase2_status()},
          {"tau", Head(c.tau(), c.nq())}};
}

nlohmann::json ToJson(const msg::StageReport& r) {
  std::string name;
  for (const auto ch : r.name()) {
    if (ch == 0) break;
    name += static_cast<char>(ch);
  }
  std::string reason;
  for (const auto ch : r.last_reject_reason()) {
    if (ch == 0) break;
    reason += static_cast<char>(ch);
  }
  return {{"stage", r.stage()},
          {"instance", r.instance()},
          {"name", name},
          {"pid", r.pid()},
          {"last_tick", r.last_tick()},
          {"inputs", r.inputs()},
          {"outputs", r.outputs()},
          {"stale", r.stale()},
          {"mismatched", r.mismatched()},
          {"failures", r.failures()},
          {"fallbacks", r.fallbacks()},
          {"safe", r.safe()},
          {"compute_median_us", r.compute_median_us()},
          {"compute_p99_us", r.compute_p99_us()},
          {"compute_max_us", r.compute_max_us()},
          {"rejected", r.rejected()},
          {"tick_jumps", r.tick_jumps()},
          {"resyncs", r.resyncs()},
          {"last_reject_reason", reason}};
}

nlohmann::json ToJson(const msg::MotionCommand& c) {
  return {{"sequence_number", c.sequence_number()},
          {"source_ns", c.source_ns()},
          {"gait", c.gait()},
          {"forward_speed", c.forward_speed()},
          {"lateral_speed", c.lateral_speed()},
          {"yaw_rate", c.yaw_rate()},
          {"base_height", c.base_height()},
          {"roll", c.roll()},
          {"pitch", c.pitch()}};
}

}  // namespace stance::bus

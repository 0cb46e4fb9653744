#include "stance/contact/contact_json.hpp"

#include <fstream>
#include <iterator>

#include "stance/core/json_text.hpp"

namespace stance::contact {
namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& source, const std::string& field, const std::string& what) {
  throw ContactJsonError(source + ": field '" + field + "': " + what);
}

const json& Member(const json& j, const char* key, const std::string& source, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) Fail(source, where + key, "missing");
  return j.at(key);
}

double Number(const json& j, const std::string& source, const std::string& field) {
  if (!j.is_number()) Fail(source, field, "expected a number, got " + std::string(j.type_name()));
  return j.get<double>();
}

VectorX Vector(const json& j, const std::string& source, const std::string& field, Index expected = -1) {
  if (!j.is_array()) Fail(source, field, "expected an array of numbers");
  if (expected >= 0 && static_cast<Index>(j.size()) != expected) {
    Fail(source, field, "expected " + std::to_string(expected) + " numbers, got " + std::to_string(j.size()));
  }
  VectorX v(static_cast<Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Index>(i)] = Number(j[i], source, field + "[" + std::to_string(i) + "]");
  return v;
}

json Array(const VectorX& v) { return json(std::vector<double>(v.data(), v.data() + v.size())); }

/// z (5n) split by component, so a reader does not need the ordering.
json Impulses(const VectorX& z) {
  const Index n = z.size() / 5;
  return {{"normal", Array(z.segment(0, n))},      {"s_plus", Array(z.segment(n, n))},
          {"s_minus", Array(z.segment(2 * n, n))}, {"t_plus", Array(z.segment(3 * n, n))},
          {"t_minus", Array(z.segment(4 * n, n))}};
}

}  // namespace

ContactProblem ContactProblemFromJson(const json& j, const std::string& source) {
  if (!j.is_object()) throw ContactJsonError(source + ": expected a JSON object at the top level");
  ContactProblem p;
  p.h = Number(Member(j, "h", source, ""), source, "h");
  const json& M = Member(j, "M", source, "");
  if (!M.is_array() || M.empty()) Fail(source, "M", "expected an array of nv rows");
  const Index nv = static_cast<Index>(M.size());
  p.M.resize(nv, nv);
  for (Index i = 0; i < nv; ++i) p.M.row(i) = Vector(M[i], source, "M[" + std::to_string(i) + "]", nv).transpose();
  p.f = Vector(Member(j, "f", source, ""), source, "f", nv);
  p.v = Vector(Member(j, "v", source, ""), source, "v", nv);
  p.qdd_des = Vector(Member(j, "qdd_des", source, ""), source, "qdd_des", nv - 6);
  const json& contacts = Member(j, "contacts", source, "");
  if (!contacts.is_array()) Fail(source, "contacts", "expected an array of contacts");
  const Index n = static_cast<Index>(contacts.size());
  p.N.resize(nv, n), p.S.resize(nv, n), p.T.resize(nv, n), p.mu.resize(n);
  for (Index i = 0; i < n; ++i) {
    const std::string where = "contacts[" + std::to_string(i) + "].";
    const json& c = contacts[static_cast<std::size_t>(i)];
    p.N.col(i) = Vector(Member(c, "n", source, where), source, where + "n", nv);
    p.S.col(i) = Vector(Member(c, "s", source, where), source, where + "s", nv);
    p.T.col(i) = Vector(Member(c, "t", source, where), source, where + "t", nv);
    p.mu[i] = Number(Member(c, "mu", source, where), source, where + "mu");
  }
  if (j.contains("effort_limit")) p.effort_limit = Vector(j.at("effort_limit"), source, "effort_limit", nv - 6);
  if (j.contains("base_velocity_des")) {
    p.base_velocity_des = Vector(j.at("base_velocity_des"), source, "base_velocity_des", 6);
  }
  const std::string error = Validate(p);
  if (!error.empty()) throw ContactJsonError(source + ": " + error);
  return p;
}

ContactProblem ReadContactProblemFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ContactJsonError(path + ": cannot open file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  json j;
  std::string error;
  if (!ParseJsonText(text, j, error)) throw ContactJsonError(path + ": " + error);
  return ContactProblemFromJson(j, path);
}

json ToJson(const ContactProblem& p) {
  json M = json::array();
  for (Index i = 0; i < p.M.rows(); ++i) M.push_back(Array(p.M.row(i).transpose()));
  json contacts = json::array();
  for (Index i = 0; i < p.contacts(); ++i) {
    contacts.push_back({{"n", Array(p.N.col(i))}, {"s", Array(p.S.col(i))}, {"t", Array(p.T.col(i))}, {"mu", p.mu[i]}});
  }
  json j = {{"h", p.h}, {"M", M}, {"f", Array(p.f)}, {"v", Array(p.v)}, {"qdd_des", Array(p.qdd_des)}, {"contacts", contacts}};
  if (p.effort_limit.size() > 0) j["effort_limit"] = Array(p.effort_limit);
  if (p.base_velocity_des.size() > 0) j["base_velocity_des"] = Array(p.base_velocity_des);
  return j;
}

json ToJson(const lcp::LcpResult& r) {
  return {{"status", lcp::ToString(r.status)}, {"verified", r.verified}, {"pivots", r.pivots},
          {"residual", r.residual},            {"warm_start", lcp::ToString(r.warm_start)},
          {"narrowed_ties", r.narrowed_ties},  {"seconds", r.seconds}};
}

json ToJson(const Phase1Result& r) {
  return {{"status", ToString(r.status)}, {"lcp", ToJson(r.lcp)}, {"frictionless_lcp", ToJson(r.frictionless)},
          {"kappa", r.kappa},             {"objective", r.objective}, {"max_violation", r.max_violation},
          {"impulses", Impulses(r.z)},    {"torques", Array(r.x)},   {"v_b_plus", Array(r.v_b_plus)},
          {"seconds", r.seconds}};
}

json ToJson(const Phase2Result& r) {
  // "lcp": the solver's report (Newton: pivots = iterations, see phase2.hpp).
  return {{"status", ToString(r.status)},    {"failure", ToString(r.failure)},
          {"method", ToString(r.method)},
          {"lcp", ToJson(r.lcp)},            {"nullspace_dim", r.nullspace_dim},
          {"objective", r.objective},        {"torque_norm", r.torque_norm},
          {"torque_norm_phase1", r.torque_norm_phase1}, {"max_violation", r.max_violation},
          {"impulses", Impulses(r.z)},       {"torques", Array(r.x)},
          {"seconds", r.seconds}};
}

}  // namespace stance::contact

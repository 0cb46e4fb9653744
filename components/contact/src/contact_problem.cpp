#include "stance/contact/contact_problem.hpp"

#include <cmath>
#include <sstream>

namespace stance::contact {
namespace {

std::string SizeMismatch(const char* field, Index rows, Index cols, Index got_rows, Index got_cols) {
  std::ostringstream out;
  out << field << ": expected " << rows << " x " << cols << ", got " << got_rows << " x " << got_cols;
  return out.str();
}

}  // namespace

std::string Validate(const ContactProblem& p) {
  const Index nv = p.M.rows();
  if (nv < 6 || p.M.cols() != nv) {
    std::ostringstream out;
    out << "M: expected a square matrix with nv >= 6 rows (6 base + joints), got " << p.M.rows()
        << " x " << p.M.cols();
    return out.str();
  }
  const Index nq = nv - 6, n = p.N.cols();
  if (!(p.h > 0.0) || !std::isfinite(p.h)) return "h: expected a finite time step > 0 s";
  if (p.f.size() != nv) return SizeMismatch("f", nv, 1, p.f.size(), 1);
  if (p.v.size() != nv) return SizeMismatch("v", nv, 1, p.v.size(), 1);
  if (p.qdd_des.size() != nq) return SizeMismatch("qdd_des", nq, 1, p.qdd_des.size(), 1);
  if (p.N.rows() != nv) return SizeMismatch("N", nv, n, p.N.rows(), p.N.cols());
  if (p.S.rows() != nv || p.S.cols() != n) return SizeMismatch("S", nv, n, p.S.rows(), p.S.cols());
  if (p.T.rows() != nv || p.T.cols() != n) return SizeMismatch("T", nv, n, p.T.rows(), p.T.cols());
  if (p.mu.size() != n) return SizeMismatch("mu", n, 1, p.mu.size(), 1);
  if (p.effort_limit.size() != 0 && p.effort_limit.size() != nq) {
    return SizeMismatch("effort_limit", nq, 1, p.effort_limit.size(), 1) + " (or empty)";
  }
  if (p.base_velocity_des.size() != 0 && p.base_velocity_des.size() != 6) {
    return SizeMismatch("base_velocity_des", 6, 1, p.base_velocity_des.size(), 1) + " (or empty)";
  }
  const struct {
    const char* name;
    bool finite;
  } fields[] = {{"M", p.M.allFinite()},   {"f", p.f.allFinite()}, {"v", p.v.allFinite()},
                {"qdd_des", p.qdd_des.allFinite()}, {"N", p.N.allFinite()}, {"S", p.S.allFinite()},
                {"T", p.T.allFinite()},   {"mu", p.mu.allFinite()},
                {"effort_limit", p.effort_limit.allFinite()},
                {"base_velocity_des", p.base_velocity_des.allFinite()}};
  for (const auto& field : fields) {
    if (!field.finite) return std::string(field.name) + ": contains NaN or infinity";
  }
  for (Index i = 0; i < n; ++i) {
    if (p.mu[i] < 0.0) return "mu[" + std::to_string(i) + "]: expected >= 0, got " + std::to_string(p.mu[i]);
  }
  for (Index i = 0; i < p.effort_limit.size(); ++i) {
    if (!(p.effort_limit[i] > 0.0)) {
      return "effort_limit[" + std::to_string(i) + "]: expected > 0, got " + std::to_string(p.effort_limit[i]);
    }
  }
  const double asym = (p.M - p.M.transpose()).cwiseAbs().maxCoeff();
  if (asym > 1e-9 * (1.0 + p.M.cwiseAbs().maxCoeff())) {
    return "M: not symmetric (largest |M - Mᵀ| entry " + std::to_string(asym) + ")";
  }
  return {};
}

bool IsWellFormed(const ContactProblem& p) {
  const Index nv = p.M.rows(), n = p.N.cols();
  if (nv < 6 || p.M.cols() != nv || !(p.h > 0.0) || !std::isfinite(p.h)) return false;
  if (p.f.size() != nv || p.v.size() != nv || p.qdd_des.size() != nv - 6) return false;
  if (p.N.rows() != nv || p.S.rows() != nv || p.S.cols() != n || p.T.rows() != nv || p.T.cols() != n) {
    return false;
  }
  if (p.mu.size() != n || (p.effort_limit.size() != 0 && p.effort_limit.size() != nv - 6)) return false;
  if (p.base_velocity_des.size() != 0 && p.base_velocity_des.size() != 6) return false;
  if (!(AllFinite(p.M) && AllFinite(p.f) && AllFinite(p.v) && AllFinite(p.qdd_des) &&
        AllFinite(p.N) && AllFinite(p.S) && AllFinite(p.T) && AllFinite(p.mu) &&
        AllFinite(p.effort_limit) && AllFinite(p.base_velocity_des))) {
    return false;
  }
  return (n == 0 || p.mu.minCoeff() >= 0.0) &&
         (p.effort_limit.size() == 0 || p.effort_limit.minCoeff() > 0.0);
}

}  // namespace stance::contact

#include "bench_check.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <limits>
#include <sstream>

namespace stance::bench {
namespace {

/// The dynamics of one step for given impulses z.
struct Step {
  Vector6 v_b_plus;
  VectorX x;                // (nq)
  VectorX normal_velocity;  // (n)
};

MatrixX RMatrix(const contact::ContactProblem& p) {
  const Index n = p.contacts();
  MatrixX R(p.nv(), 5 * n);
  R << p.N, p.S, -p.S, p.T, -p.T;
  return R;
}

Step Evaluate(const contact::ContactProblem& p, const VectorX& z) {
  const Index nq = p.nq();
  const double h = p.h;
  const MatrixX R = RMatrix(p);
  const Matrix6 A = p.M.topLeftCorner<6, 6>();
  const MatrixX B = p.M.topRightCorner(6, nq);
  const MatrixX C = p.M.bottomRightCorner(nq, nq);
  Step s;
  const Vector6 rhs = R.topRows<6>() * z + h * p.f.head<6>() - h * B * p.qdd_des;
  s.v_b_plus = p.v.head<6>() + A.llt().solve(rhs);
  const VectorX v_q_plus = p.v.tail(nq) + h * p.qdd_des;
  s.x = (B.transpose() * (s.v_b_plus - p.v.head<6>()) + h * C * p.qdd_des - R.bottomRows(nq) * z) /
            h -
        p.f.tail(nq);
  s.normal_velocity =
      p.N.topRows<6>().transpose() * s.v_b_plus + p.N.bottomRows(nq).transpose() * v_q_plus;
  return s;
}

double FrictionViolation(const contact::ContactProblem& p, const VectorX& z) {
  const Index n = p.contacts();
  double worst = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double tangential = z(n + i) + z(2 * n + i) + z(3 * n + i) + z(4 * n + i);
    worst = std::max(worst, tangential - p.mu(i) * z(i));
  }
  return worst;
}

/// Common feasibility and consistency checks; appends failures to `out`.
void CheckPoint(const char* phase, const contact::ContactProblem& p, const VectorX& z,
                const VectorX& x, double tol, std::ostringstream& out, Step* step_out) {
  const Index n = p.contacts();
  if (z.size() != 5 * n || x.size() != p.nq() || !z.allFinite() || !x.allFinite()) {
    out << phase << ": missing or non-finite z/x; ";
    return;
  }
  const Step s = Evaluate(p, z);
  // Scales: impulses and velocities of this step (the weight's impulse m g h
  // is a floor for the impulse scale, gravity's velocity change for speeds).
  const double z_scale = std::max(z.lpNorm<Eigen::Infinity>(), 1e-12);
  const double v_scale =
      std::max({s.v_b_plus.lpNorm<Eigen::Infinity>(), p.v.lpNorm<Eigen::Infinity>(),
                (s.v_b_plus - p.v.head<6>()).lpNorm<Eigen::Infinity>(), 1e-12});
  const double x_scale = std::max(s.x.lpNorm<Eigen::Infinity>(), 1.0);
  if (z.minCoeff() < -tol * z_scale) out << phase << ": z < 0 (" << z.minCoeff() << "); ";
  const double friction = FrictionViolation(p, z);
  if (friction > tol * z_scale) out << phase << ": friction violated by " << friction << "; ";
  const double penetration = -s.normal_velocity.minCoeff();
  if (penetration > tol * v_scale) out << phase << ": penetration " << penetration << " m/s; ";
  const double torque_error = (x - s.x).lpNorm<Eigen::Infinity>();
  if (torque_error > tol * x_scale) out << phase << ": x != x(z) by " << torque_error << "; ";
  if (step_out) *step_out = s;
}

}  // namespace

std::string CheckPhase1(const contact::ContactProblem& p, const contact::Phase1Result& r1,
                        double tol) {
  std::ostringstream out;
  if (r1.status != contact::PhaseStatus::kSolved) {
    out << "phase1: status " << contact::ToString(r1.status) << " (lcp "
        << lcp::ToString(r1.lcp.status) << "); ";
    return out.str();
  }
  if (!r1.lcp.verified) out << "phase1: LCP not verified; ";
  Step s;
  s.v_b_plus.setConstant(std::numeric_limits<double>::quiet_NaN());
  CheckPoint("phase1", p, r1.z, r1.x, tol, out, &s);
  const double v_err = (r1.v_b_plus - s.v_b_plus).lpNorm<Eigen::Infinity>();
  const double v_scale = std::max(s.v_b_plus.lpNorm<Eigen::Infinity>(), 1e-6);
  if (!(v_err <= tol * v_scale)) out << "phase1: v_b_plus differs by " << v_err << "; ";
  if (r1.kappa > 0.0 && r1.z.size() == 5 * p.contacts()) {
    const double total = r1.z.head(p.contacts()).sum();
    if (total > r1.kappa * (1.0 + tol))
      out << "phase1: sum c_N " << total << " > kappa " << r1.kappa << "; ";
  }
  return out.str();
}

std::string CheckPhase2(const contact::ContactProblem& p, const contact::Phase1Result& r1,
                        const contact::Phase2Result& r2, double tol) {
  std::ostringstream out;
  if (r2.status != contact::PhaseStatus::kSolved) {
    out << "phase2: status " << contact::ToString(r2.status) << " (failure "
        << contact::ToString(r2.failure) << ", lcp " << lcp::ToString(r2.lcp.status) << "); ";
    return out.str();
  }
  if (!r2.lcp.verified) out << "phase2: LCP not verified; ";
  CheckPoint("phase2", p, r2.z, r2.x, tol, out, nullptr);
  if (r2.z.size() == r1.z.size() && r2.z.allFinite()) {
    const MatrixX R_b = RMatrix(p).topRows<6>();
    const double wrench_change = (R_b * (r2.z - r1.z)).lpNorm<Eigen::Infinity>();
    const double wrench_scale = std::max((R_b * r1.z).lpNorm<Eigen::Infinity>(), 1e-12);
    if (wrench_change > tol * wrench_scale) {
      out << "phase2: base impulse changed by " << wrench_change << "; ";
    }
    if (r2.x.size() == r1.x.size() && r2.x.norm() > r1.x.norm() * (1.0 + tol) + tol) {
      out << "phase2: torque norm grew " << r1.x.norm() << " -> " << r2.x.norm() << "; ";
    }
  }
  return out.str();
}

}  // namespace stance::bench

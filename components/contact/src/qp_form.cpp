#include "stance/contact/qp_form.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

#include "contact_terms.hpp"
#include "nullspace.hpp"

namespace stance::contact {

double DenseQp::MaxViolation(const VectorX& x) const {
  double worst = 0.0;
  if (A.rows() > 0) worst = std::max(worst, (b - A * x).maxCoeff());
  if (nonnegative && x.size() > 0) worst = std::max(worst, -x.minCoeff());
  return std::max(worst, 0.0);
}

namespace {

void RequireValid(const ContactProblem& problem) {
  const std::string error = Validate(problem);
  if (!error.empty()) throw std::invalid_argument("contact problem: " + error);
}

MatrixX RMatrix(const ContactProblem& problem) {
  MatrixX R(problem.nv(), 5 * problem.contacts());
  internal::AssembleR(problem, R);
  return R;
}

}  // namespace

void TorquesFromImpulses(const ContactProblem& problem, const VectorX& z, VectorX& x,
                         Vector6& v_b_plus) {
  RequireValid(problem);
  const Index nq = problem.nq();
  if (z.size() != 5 * problem.contacts()) {
    throw std::invalid_argument("TorquesFromImpulses: z has " + std::to_string(z.size()) +
                                " entries, the problem needs 5n = " +
                                std::to_string(5 * problem.contacts()));
  }
  const double h = problem.h;
  const Matrix6 A = problem.M.topLeftCorner<6, 6>();
  const Eigen::LLT<Matrix6> llt(A);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("contact problem: M's base block is not positive definite");
  const MatrixX B = problem.M.topRightCorner(6, nq);
  const MatrixX C = problem.M.bottomRightCorner(nq, nq);
  const MatrixX R = RMatrix(problem);
  const Vector6 v_b = problem.v.head<6>();
  const Vector6 p = v_b + llt.solve(h * (problem.f.head<6>() - B * problem.qdd_des));
  v_b_plus = llt.solve(R.topRows(6) * z) + p;  // Z z + p
  x = (B.transpose() * (v_b_plus - v_b) + h * (C * problem.qdd_des) - R.bottomRows(nq) * z) / h -
      problem.f.tail(nq);
}

DenseQp BuildPhase1Qp(const ContactProblem& problem, double kappa, Phase1Objective objective) {
  RequireValid(problem);
  const Index nq = problem.nq(), n = problem.contacts(), m = 5 * n;
  const double h = problem.h;
  const Matrix6 A = problem.M.topLeftCorner<6, 6>();
  const Eigen::LLT<Matrix6> llt(A);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("contact problem: M's base block is not positive definite");
  const MatrixX B = problem.M.topRightCorner(6, nq);
  const MatrixX R = RMatrix(problem);
  const MatrixX R_b = R.topRows(6);
  const VectorX vq_plus = problem.v.tail(nq) + h * problem.qdd_des;
  const Vector6 p = problem.v.head<6>() + llt.solve(h * (problem.f.head<6>() - B * problem.qdd_des));
  const Vector6 u = TracksBaseTarget(problem, objective)
                        ? Vector6(p - problem.base_velocity_des)
                        : Vector6(p + llt.solve(B * vq_plus));
  const MatrixX Z = llt.solve(R_b);

  DenseQp qp;
  qp.H = R_b.transpose() * Z;
  qp.c = R_b.transpose() * u;
  const Index rows = 2 * n + (kappa >= 0.0 ? 1 : 0);
  qp.A = MatrixX::Zero(rows, m);
  for (Index i = 0; i < n; ++i) {
    qp.A(i, i) = problem.mu[i];
    for (Index k = 1; k <= 4; ++k) qp.A(i, k * n + i) = -1.0;
  }
  const MatrixX N_b = problem.N.topRows(6);
  qp.A.middleRows(n, n) = N_b.transpose() * Z;
  qp.b = VectorX::Zero(rows);
  qp.b.segment(n, n) = -(N_b.transpose() * p + problem.N.bottomRows(nq).transpose() * vq_plus);
  if (kappa >= 0.0) {
    qp.A.row(2 * n).head(n).setConstant(-1.0);
    qp.b[2 * n] = -kappa;
  }
  qp.nonnegative = true;
  return qp;
}

DenseQp BuildPhase2Qp(const ContactProblem& problem, const VectorX& z_star, const VectorX& x_star,
                      const Phase2Parameters& params, MatrixX* nullspace) {
  RequireValid(problem);
  const Index nq = problem.nq(), n = problem.contacts(), m = 5 * n;
  if (z_star.size() != m) throw std::invalid_argument("z_star: expected 5n entries");
  if (x_star.size() != nq) throw std::invalid_argument("x_star: expected nq entries");
  const MatrixX R = RMatrix(problem);
  MatrixX householder_storage(m, 6), basis_storage(m, m);
  VectorX work(m);
  MatrixMap householder(householder_storage.data(), m, 6), basis(basis_storage.data(), m, m);
  const Index dim = internal::SubspaceBySvd(R.topRows(6), params.rank_tolerance,
                                            internal::Subspace::kNullspace, householder, basis, work.data());
  const MatrixX P = basis.leftCols(dim);
  const MatrixX W_z = R.bottomRows(nq) / problem.h;
  const MatrixX W = W_z * P;
  const double eps = params.regularization * std::max(W_z.squaredNorm(), 1e-300);

  DenseQp qp;
  qp.H = W.transpose() * W + eps * MatrixX::Identity(dim, dim);
  qp.A.resize(6 * n, dim);
  qp.A.topRows(m) = P;
  MatrixX KfP(n, dim);
  internal::FrictionRows(problem, P, KfP);
  qp.A.bottomRows(n) = KfP;
  qp.b.resize(6 * n);
  qp.b.head(m) = -z_star;
  for (Index i = 0; i < n; ++i) {
    qp.b[m + i] = -(problem.mu[i] * z_star[i] - z_star[n + i] - z_star[2 * n + i] -
                    z_star[3 * n + i] - z_star[4 * n + i]);
  }
  qp.nonnegative = false;
  qp.c = eps * (P.transpose() * z_star) - W.transpose() * x_star;
  if (nullspace) *nullspace = P;
  return qp;
}

DenseQp BuildPhase2EdgeQp(const ContactProblem& problem, const VectorX& z_star,
                          const VectorX& x_star, const Phase2Parameters& params) {
  RequireValid(problem);
  const Index nq = problem.nq(), n = problem.contacts(), g = 4 * n;
  if (z_star.size() != 5 * n) throw std::invalid_argument("z_star: expected 5n entries");
  if (x_star.size() != nq) throw std::invalid_argument("x_star: expected nq entries");
  const MatrixX R = RMatrix(problem);
  MatrixX Gamma(6, g), Y(nq, g);
  internal::EdgeImpulses(problem, 0, 6, 1.0, Gamma);
  internal::EdgeImpulses(problem, 6, nq, 1.0 / problem.h, Y);
  const VectorX a = x_star + R.bottomRows(nq) * z_star / problem.h;
  const VectorX b = R.topRows(6) * z_star;
  const double eps = params.regularization * std::max(Y.squaredNorm(), 1e-300);
  DenseQp qp;
  qp.H = Y.transpose() * Y + eps * MatrixX::Identity(g, g);
  qp.c = -Y.transpose() * a;
  qp.A.resize(12, g);
  qp.A.topRows(6) = Gamma;
  qp.A.bottomRows(6) = -Gamma;
  qp.b.resize(12);
  qp.b.head(6) = b;
  qp.b.tail(6) = -b;
  qp.nonnegative = true;
  return qp;
}

}  // namespace stance::contact

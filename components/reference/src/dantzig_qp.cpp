#include "stance/reference/dantzig_qp.hpp"

#include <dart/external/odelcpsolver/error.h>
#include <dart/external/odelcpsolver/lcp.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <stdexcept>

#include "stance/core/clock.hpp"

namespace stance::reference {
namespace {

namespace ode = dart::external::ode;

std::atomic<long> g_ode_messages{0};

/// ODE's failed internal assertions (dDebug) and fatal errors (dError) would
/// print and abort(); they are turned into this exception instead, which
/// unwinds through ODE's C++ frames back to Solve() (ODE leaks its scratch
/// arrays then, which is acceptable for a failed reference solve).
struct OdeFailure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

void CountOdeMessage(int /*errnum*/, const char* /*msg*/, va_list /*ap*/) { ++g_ode_messages; }

void ThrowOdeFailure(int errnum, const char* msg, va_list ap) {
  char text[256];
  std::vsnprintf(text, sizeof text, msg, ap);
  throw OdeFailure("ODE error " + std::to_string(errnum) + ": " + text);
}

void InstallHandlers() {
  static const bool installed = [] {
    ode::dSetMessageHandler(&CountOdeMessage);
    ode::dSetDebugHandler(&ThrowOdeFailure);
    ode::dSetErrorHandler(&ThrowOdeFailure);
    return true;
  }();
  (void)installed;
}

}  // namespace

long OdeMessageCount() {
  InstallHandlers();
  return g_ode_messages.load();
}

DantzigQpSolver::DantzigQpSolver(const DantzigParameters& params) : params_(params) {
  InstallHandlers();
}

/// The QP as ODE's LCP over the multipliers λ of Ā = [A; I] (I when
/// nonnegative): what SolveAtCfm reads.
struct DantzigQpSolver::OdeLcp {
  const contact::DenseQp& qp;
  const Eigen::LLT<MatrixX>& llt;  ///< H (+ δI) = L Lᵀ (m × m).
  const MatrixX& Y;                ///< L⁻¹ Āᵀ (m × rows).
  const MatrixX& A_ode;            ///< D YᵀY D (rows × rows).
  const VectorX& D;                ///< The Jacobi scaling (rows): unit diagonal in A_ode.
  double delta;                    ///< The Hessian's regularization δ (0: none).
  int solves;                      ///< Proximal steps (1 when H was not regularized).
};

ReferenceResult DantzigQpSolver::Solve(const contact::DenseQp& qp) {
  const Stopwatch watch;
  ReferenceResult result;
  const std::string bad = ValidateQp(qp);
  if (!bad.empty()) {
    result.status = ReferenceStatus::kBadInput;
    result.message = bad;
    result.seconds = watch.Seconds();
    return result;
  }
  const Index m = qp.variables();
  const Index k = qp.A.rows();
  const Index rows = k + (qp.nonnegative ? m : 0);  // rows of Ā

  // H = L Lᵀ, regularized when singular.
  const double hmax = m > 0 ? std::max(qp.H.diagonal().cwiseAbs().maxCoeff(), 1e-300) : 1.0;
  Eigen::LLT<MatrixX> llt(qp.H);
  bool singular = llt.info() != Eigen::Success;
  if (!singular && m > 0) {
    const double pivot = llt.matrixLLT().diagonal().minCoeff();
    singular = pivot * pivot < params_.singular_ratio * hmax;
  }
  if (singular) {
    result.regularization = params_.hessian_regularization * hmax;
    llt.compute(qp.H + result.regularization * MatrixX::Identity(m, m));
    if (llt.info() != Eigen::Success) {
      result.status = ReferenceStatus::kFailed;
      result.message = "H + δI is not positive definite (H not PSD?)";
      result.seconds = watch.Seconds();
      return result;
    }
  }
  const double delta = result.regularization;

  // Ā = [A; I], Y = L⁻¹ Āᵀ: A_ode = YᵀY, and for a linear term c',
  // b_ode = b̄ + Yᵀ L⁻¹ c', x = L⁻ᵀ (Y λ − L⁻¹ c').
  MatrixX Abar_t(m, rows);
  Abar_t.leftCols(k) = qp.A.transpose();
  if (qp.nonnegative) Abar_t.rightCols(m).setIdentity();
  const MatrixX Y = llt.matrixL().solve(Abar_t);
  if (rows == 0) {  // unconstrained: x = −H⁻¹ c
    result.x = -llt.solve(qp.c);
    result.status = ReferenceStatus::kSolved;
    result.message = "unconstrained";
    Evaluate(qp, result);
    result.seconds = watch.Seconds();
    return result;
  }
  MatrixX A_ode = Y.transpose() * Y;
  // Jacobi scaling (the LCP is invariant under λ = D λ', D > 0 diagonal):
  // unit diagonal, then the constraint force mixing ε on it.
  const VectorX D = A_ode.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  A_ode = D.asDiagonal() * A_ode * D.asDiagonal();

  const int solves = singular ? 1 + std::max(0, params_.proximal_iterations) : 1;
  const double b_scale = std::max(k > 0 ? qp.b.lpNorm<Eigen::Infinity>() : 0.0, 1e-12);
  const OdeLcp lcp{qp, llt, Y, A_ode, D, delta, solves};

  // ε escalates by 100× (up to max_dual_regularization) while the answer
  // fails or violates the constraints by more than accept_violation of their scale.
  bool solved = false;
  double best_violation = INFINITY;
  VectorX x;
  std::string message;
  for (double eps = params_.dual_regularization;; eps *= 100.0) {
    message.clear();
    const bool ok = SolveAtCfm(lcp, eps, x, message, result);
    const double violation = ok ? MaxViolation(qp, x) : INFINITY;
    if (ok && violation < best_violation) {
      best_violation = violation;
      result.x = x;
      result.message = message + " (CFM " + std::to_string(eps) + ")";
      solved = true;
    } else if (!solved) {
      result.x = x;
      result.message = message;
    }
    const double x_scale = std::max(b_scale, x.size() ? x.lpNorm<Eigen::Infinity>() : 0.0);
    if ((ok && violation <= params_.accept_violation * x_scale) ||
        eps * 100.0 > params_.max_dual_regularization)
      break;
  }
  result.status = solved ? ReferenceStatus::kSolved : ReferenceStatus::kFailed;
  Evaluate(qp, result);
  result.seconds = watch.Seconds();
  return result;
}

bool DantzigQpSolver::SolveAtCfm(const OdeLcp& lcp, double eps, VectorX& x, std::string& message,
                                 ReferenceResult& result) {
  const contact::DenseQp& qp = lcp.qp;
  const Eigen::LLT<MatrixX>& llt = lcp.llt;
  const MatrixX& Y = lcp.Y;
  const MatrixX& A_ode = lcp.A_ode;
  const VectorX& D = lcp.D;
  const double delta = lcp.delta;
  const Index m = qp.variables();
  const Index k = qp.A.rows();
  const Index rows = Y.cols();
  const int n = static_cast<int>(rows);
  const std::size_t nskip = static_cast<std::size_t>(dPAD(n));
  x.setZero(m);
  for (int step = 0; step < lcp.solves; ++step) {
    // Proximal point: min ½xᵀHx + cᵀx + ½δ‖x − x_prev‖² has linear term c − δ x_prev.
    const VectorX yc = llt.matrixL().solve(step == 0 ? qp.c : VectorX(qp.c - delta * x));
    VectorX b_ode = Y.transpose() * yc;
    b_ode.head(k) += qp.b;
    b_ode = D.cwiseProduct(b_ode);
    // ODE's layout: row-major, leading dimension dPAD(n); the lower triangle
    // is read and A, b are overwritten, so they are copied for every call.
    a_.assign(static_cast<std::size_t>(n) * nskip, 0.0);
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j <= i; ++j) {
        a_[static_cast<std::size_t>(i) * nskip + j] = A_ode(i, j) + (i == j ? eps : 0.0);
      }
    }
    lambda_.assign(static_cast<std::size_t>(n), 0.0);
    w_.assign(static_cast<std::size_t>(n), 0.0);
    b_.assign(b_ode.data(), b_ode.data() + n);
    lo_.assign(static_cast<std::size_t>(n), 0.0);
    hi_.assign(static_cast<std::size_t>(n), dInfinity);
    const long messages_before = g_ode_messages.load();
    const Stopwatch core;
    bool ok = false;
    try {
      ok = ode::dSolveLCP(n, a_.data(), lambda_.data(), b_.data(), w_.data(), /*nub=*/0,
                          lo_.data(), hi_.data(), /*findex=*/nullptr,
                          /*earlyTermination=*/false);
    } catch (const OdeFailure& e) {
      message = e.what();
      ok = false;
    }
    result.solver_seconds += core.Seconds();
    ++result.iterations;
    const long messages = g_ode_messages.load() - messages_before;
    if (!ok || messages > 0) {
      if (message.empty())
        message = "dSolveLCP: " + std::string(ok ? "true" : "false") + " (" +
                  std::to_string(messages) + " ODE messages)";
      return false;
    }
    const VectorX lambda = D.cwiseProduct(Eigen::Map<const VectorX>(lambda_.data(), rows));
    x = llt.matrixU().solve(Y * lambda - yc);
  }
  message = "dSolveLCP: true";
  return x.allFinite();
}

}  // namespace stance::reference

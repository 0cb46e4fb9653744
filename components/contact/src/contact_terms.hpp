// Pieces of the contact QPs shared by Phase I, Phase II and the explicit QP
// forms. Internal to stance_contact. Notation: docs/contact-qp.md.
#pragma once

#include <algorithm>

#include "stance/contact/contact_problem.hpp"

namespace stance::contact::internal {

/// R = [N, S, −S, T, −T] (nv × 5n): generalized impulse of each z entry.
template <typename Out>
void AssembleR(const ContactProblem& p, Out& R) {
  const Index n = p.contacts();
  R.middleCols(0, n) = p.N;
  R.middleCols(n, n) = p.S;
  R.middleCols(2 * n, n) = -p.S;
  R.middleCols(3 * n, n) = p.T;
  R.middleCols(4 * n, n) = -p.T;
}

/// out −= rows [first, first + rows) of R z = N c_N + S (c_S⁺ − c_S⁻) +
/// T (c_T⁺ − c_T⁻), without forming R (z: 5n, out: rows).
template <typename Z, typename Out>
void SubtractGeneralizedImpulse(const ContactProblem& p, const Z& z, Index first, Index rows,
                                Out& out) {
  const Index n = p.contacts();
  for (Index i = 0; i < n; ++i) {
    out.noalias() -= z[i] * p.N.col(i).segment(first, rows);
    out.noalias() -= (z[n + i] - z[2 * n + i]) * p.S.col(i).segment(first, rows);
    out.noalias() -= (z[3 * n + i] - z[4 * n + i]) * p.T.col(i).segment(first, rows);
  }
}

/// Row i of the friction constraints applied to the rows of X (5n × k):
/// out.row(i) = μ_i X_N,i − X_S⁺,i − X_S⁻,i − X_T⁺,i − X_T⁻,i  (n × k).
template <typename In, typename Out>
void FrictionRows(const ContactProblem& p, const In& X, Out& out) {
  const Index n = p.contacts();
  for (Index i = 0; i < n; ++i) {
    out.row(i) = p.mu[i] * X.row(i) - X.row(n + i) - X.row(2 * n + i) - X.row(3 * n + i) -
                 X.row(4 * n + i);
  }
}

/// Largest violation of the friction rows on z (5n) [N·s]; 0 when inside.
template <typename Vec>
double FrictionViolation(const ContactProblem& p, const Vec& z) {
  const Index n = p.contacts();
  double worst = 0.0;
  for (Index i = 0; i < n; ++i) {
    const double slack = p.mu[i] * z[i] - z[n + i] - z[2 * n + i] - z[3 * n + i] - z[4 * n + i];
    worst = std::max(worst, -slack);
  }
  return worst;
}

/// Rows [first, first + rows) of the generalized impulse of each friction-
/// pyramid edge, times `scale`: out.col(k n + i) for edge k of contact i
/// (n̂+μŝ, n̂−μŝ, n̂+μt̂, n̂−μt̂), out: rows × 4n.
template <typename Out>
void EdgeImpulses(const ContactProblem& p, Index first, Index rows, double scale, Out& out) {
  const Index n = p.contacts();
  for (Index i = 0; i < n; ++i) {
    const double mu = p.mu[i];
    const auto N = p.N.col(i).segment(first, rows);
    const auto S = p.S.col(i).segment(first, rows);
    const auto T = p.T.col(i).segment(first, rows);
    out.col(i) = scale * (N + mu * S);
    out.col(n + i) = scale * (N - mu * S);
    out.col(2 * n + i) = scale * (N + mu * T);
    out.col(3 * n + i) = scale * (N - mu * T);
  }
}

/// Contact impulses z (5n) of friction-pyramid edge weights β (4n; edge k of
/// contact i — n̂+μŝ, n̂−μŝ, n̂+μt̂, n̂−μt̂ — at k n + i), opposite tangential
/// components netted, so that R z = Σ β_j (generalized impulse of edge j)
/// exactly and at most one of each opposite pair is nonzero.
template <typename Beta, typename Z>
void ImpulsesFromEdgeWeights(const ContactProblem& p, const Beta& beta, Z& z) {
  const Index n = p.contacts();
  for (Index i = 0; i < n; ++i) {
    const double mu = p.mu[i];
    const double b0 = beta[i], b1 = beta[n + i], b2 = beta[2 * n + i], b3 = beta[3 * n + i];
    const double c_s = mu * (b0 - b1), c_t = mu * (b2 - b3);
    z[i] = b0 + b1 + b2 + b3;
    z[n + i] = std::max(c_s, 0.0);
    z[2 * n + i] = std::max(-c_s, 0.0);
    z[3 * n + i] = std::max(c_t, 0.0);
    z[4 * n + i] = std::max(-c_t, 0.0);
  }
}

/// Edge weights β ≥ 0 (4n) that represent contact impulses z (5n) inside the
/// friction rows: per contact, the net tangential impulse on its own edges
/// plus the rest of c_N spread evenly over the four.
template <typename Z, typename Beta>
void EdgeWeights(const ContactProblem& p, const Z& z, Beta& beta) {
  const Index n = p.contacts();
  for (Index i = 0; i < n; ++i) {
    const double mu = p.mu[i];
    double e[4] = {0.0, 0.0, 0.0, 0.0};
    if (mu > 0.0) {
      const double s = z[n + i] - z[2 * n + i], t = z[3 * n + i] - z[4 * n + i];
      e[0] = std::max(s, 0.0) / mu, e[1] = std::max(-s, 0.0) / mu;
      e[2] = std::max(t, 0.0) / mu, e[3] = std::max(-t, 0.0) / mu;
    }
    const double spread = std::max(0.0, z[i] - (e[0] + e[1] + e[2] + e[3])) / 4.0;
    for (Index k = 0; k < 4; ++k) beta[k * n + i] = e[k] + spread;
  }
}

}  // namespace stance::contact::internal

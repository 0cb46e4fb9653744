// Pieces of the contact QPs shared by Phase I, Phase II and the explicit QP
// forms. Internal to stance_contact. Notation: docs/contact-qp.md.
#pragma once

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

}  // namespace stance::contact::internal

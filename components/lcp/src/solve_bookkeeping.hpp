// What every Lemke variant does around its pivoting, in one place: the
// result's status and timing, z and the basis cleared on failure, the
// trivial case, and the verification of a point on the original problem.
// Internal to stance_lcp.
#pragma once

#include <algorithm>
#include <cmath>

#include "stance/core/clock.hpp"
#include "stance/lcp/lemke.hpp"

namespace stance::lcp::internal {

class SolveBookkeeping {
 public:
  /// z (n): the caller's output; basis: optional warm start / output.
  SolveBookkeeping(Eigen::Ref<VectorX> z, LcpBasis* basis) : z_(z), basis_(basis) {
    result_.residual = INFINITY;
  }

  LcpResult& result() { return result_; }

  /// Sizes or data unusable: z zeroed when it has the problem's size.
  LcpResult BadInput(Index n) {
    if (z_.size() == n) z_.setZero();
    if (basis_) basis_->Clear();
    result_.status = LcpStatus::kBadInput;
    result_.seconds = clock_.Seconds();
    return result_;
  }

  /// Ends the solve; z and the basis are cleared unless IsSolved(status).
  LcpResult Finish(LcpStatus status) {
    result_.status = status;
    result_.seconds = clock_.Seconds();
    if (!IsSolved(status)) {
      z_.setZero();
      result_.verified = false;
      if (basis_) basis_->Clear();
    }
    return result_;
  }

  /// q ≥ 0: z = 0 (already in z) solves it; the basis becomes all-slack.
  LcpResult Trivial(Index n) {
    result_.verified = true;
    result_.residual = 0.0;
    if (basis_) {
      basis_->z_basic.assign(n, 0);
      basis_->size = n;
    }
    return Finish(LcpStatus::kTrivial);
  }

  /// Accepts z (in the caller's z) when ‖min(ẑ, ŵ)‖∞ of the scaled problem
  /// (ẑ = z m_scale / q_scale, ŵ = w / q_scale), or `negativity` (how far
  /// below zero the raw z went before it was clamped), is within
  /// tolerance · (1 + ‖ẑ‖∞). w = M z + q on the original problem.
  template <typename W>
  bool Verify(const W& w, double m_scale, double q_scale, double negativity, double tolerance) {
    double scaled_residual = negativity, z_norm = 0.0;
    for (Index i = 0; i < z_.size(); ++i) {
      const double zi = z_[i] * (m_scale / q_scale), wi = w[i] / q_scale;
      scaled_residual = std::max(scaled_residual, std::abs(std::min(zi, wi)));
      z_norm = std::max(z_norm, zi);
    }
    if (scaled_residual > tolerance * (1.0 + z_norm)) return false;
    result_.verified = true;
    result_.residual = 0.0;
    for (Index i = 0; i < z_.size(); ++i) {
      result_.residual = std::max(result_.residual, std::abs(std::min(z_[i], w[i])));
    }
    return true;
  }

 private:
  const Stopwatch clock_;
  LcpResult result_;
  Eigen::Ref<VectorX> z_;
  LcpBasis* basis_;
};

}  // namespace stance::lcp::internal

// Lemke's algorithm with an explicit basis inverse, lexicographic ratio test
// and a principal-pivot-transform warm start. See lemke.hpp and docs/solver.md.
#include "stance/lcp/lemke.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dense_lu.hpp"
#include "solve_bookkeeping.hpp"

namespace stance::lcp {

const char* ToString(LcpStatus status) {
  switch (status) {
    case LcpStatus::kSolved: return "solved";
    case LcpStatus::kTrivial: return "trivial";
    case LcpStatus::kRayTermination: return "ray_termination";
    case LcpStatus::kPivotCap: return "pivot_cap";
    case LcpStatus::kNumericalFailure: return "numerical_failure";
    case LcpStatus::kBadInput: return "bad_input";
  }
  return "unknown";
}

const char* ToString(WarmStart warm_start) {
  switch (warm_start) {
    case WarmStart::kNone: return "none";
    case WarmStart::kAccepted: return "accepted";
    case WarmStart::kRejected: return "rejected";
  }
  return "unknown";
}

LcpWorkspace::LcpWorkspace(Index capacity)
    : capacity_(capacity),
      mw_(capacity * capacity),
      qw_(capacity),
      binv_(capacity * capacity),
      lu_(capacity * capacity),
      xb_(capacity),
      col_(capacity),
      tmp_(2 * capacity),
      aux_(capacity * capacity),
      basis_(capacity),
      position_(2 * capacity + 1),
      perm_(capacity),
      order_(capacity),
      ties_(capacity),
      swapped_(capacity) {}

double LcpResidual(const ConstMatrixRef& M, const ConstVectorRef& q, const ConstVectorRef& z) {
  const VectorX w = M * z + q;
  double r = 0.0;
  for (Index i = 0; i < z.size(); ++i) r = std::max(r, std::abs(std::min(z[i], w[i])));
  return r;
}

namespace {

/// Variables are numbered w_0..w_{n-1}, z_0..z_{n-1}, z₀ = 2n.
/// One solve on the working problem (Mw, qw), which the warm start may have
/// transformed; all views point into the workspace.
class Pivoting {
 public:
  Pivoting(Index n, const LemkeParameters& params, std::vector<double>& mw,
           std::vector<double>& qw, std::vector<double>& binv, std::vector<double>& lu,
           std::vector<double>& xb, std::vector<double>& col, std::vector<double>& tmp,
           std::vector<int>& basis, std::vector<int>& position, std::vector<int>& perm,
           std::vector<int>& ties)
      : n_(n),
        params_(params),
        mw_(mw.data(), n, n),
        qw_(qw.data(), n),
        binv_(binv.data(), n, n),
        lu_(lu.data(), n, n),
        xb_(xb.data(), n),
        col_(col.data(), n),
        tmp_(tmp.data()),
        basis_(basis.data()),
        position_(position.data()),
        perm_(perm.data()),
        ties_(ties.data()) {
    max_pivots_ = params.max_pivots > 0 ? params.max_pivots : static_cast<int>(20 * n + 100);
    refactor_interval_ =
        params.refactor_interval > 0 ? params.refactor_interval : static_cast<int>(std::max<Index>(n, 25));
  }

  /// Runs Lemke from the all-slack basis. Returns kSolved with a
  /// complementary basis (z₀ nonbasic), or the failure.
  LcpStatus Run() {
    binv_.setIdentity();
    xb_ = qw_;
    for (Index i = 0; i < n_; ++i) basis_[i] = Var(i), position_[Var(i)] = static_cast<int>(i);
    for (Index i = 0; i <= n_; ++i) position_[n_ + i] = -1;

    Index r = 0;
    for (Index i = 1; i < n_; ++i) {
      // Ties go to the larger index: the lexicographic order of the rows of I.
      if (qw_[i] <= qw_[r]) r = i;
    }
    if (qw_[r] >= 0.0) return LcpStatus::kSolved;  // already complementary

    // z₀ enters with column −1; it blocks at the most negative row.
    col_.setConstant(-1.0);
    int leaving = basis_[r];
    PivotOn(r, Z0());
    int entering = Complement(leaving);

    while (true) {
      if (pivots_ >= max_pivots_) return LcpStatus::kPivotCap;
      EnteringColumn(entering);
      const Index row = RatioTest();
      if (row < 0) return LcpStatus::kRayTermination;
      leaving = basis_[row];
      PivotOn(row, entering);
      if (leaving == Z0()) return Refine() ? LcpStatus::kSolved : LcpStatus::kNumericalFailure;
      entering = Complement(leaving);
      if (pivots_ % refactor_interval_ == 0 && !Refactor()) return LcpStatus::kNumericalFailure;
    }
  }

  /// Refactors the final basis from scratch (used when verification fails).
  bool Refactor() {
    ++refactorizations_;
    for (Index j = 0; j < n_; ++j) Column(basis_[j], lu_.col(j));
    if (internal::LuFactor(lu_, perm_) < 1e-14) return false;
    // binv = B⁻¹ column by column, then xB = B⁻¹ q.
    for (Index j = 0; j < n_; ++j) {
      auto c = binv_.col(j);
      c.setZero();
      c[j] = 1.0;
      internal::LuSolveInPlace(lu_, perm_, c, tmp_);
    }
    xb_.noalias() = binv_ * qw_;
    return xb_.allFinite();
  }

  /// Value of variable v in the current basic solution (0 if nonbasic).
  double Value(int v) const { return position_[v] >= 0 ? xb_[position_[v]] : 0.0; }
  bool IsBasic(int v) const { return position_[v] >= 0; }
  int pivots() const { return pivots_; }
  int refactorizations() const { return refactorizations_; }
  int Var(Index i) const { return static_cast<int>(i); }          // w_i
  int ZVar(Index i) const { return static_cast<int>(n_ + i); }    // z_i
  int Z0() const { return static_cast<int>(2 * n_); }

 private:
  int Complement(int v) const { return v < n_ ? v + static_cast<int>(n_) : v - static_cast<int>(n_); }

  /// Column of variable v in [I, −Mw, −1].
  template <typename Out>
  void Column(int v, Out&& out) const {
    if (v < n_) {
      out.setZero();
      out[v] = 1.0;
    } else if (v < 2 * n_) {
      out = -mw_.col(v - n_);
    } else {
      out.setConstant(-1.0);
    }
  }

  /// col = B⁻¹ a_v.
  void EnteringColumn(int v) {
    if (v < n_) {
      col_ = binv_.col(v);
    } else {
      col_.noalias() = binv_ * mw_.col(v - n_);  // -(...) would build a temporary
      col_ = -col_;
    }
  }

  /// Lexicographic minimum-ratio test on the rows with col_i > tolerance.
  /// Returns the leaving row, or -1 for ray termination.
  Index RatioTest() {
    const double dmax = col_.cwiseAbs().maxCoeff();
    const double tol = params_.pivot_tolerance * std::max(1.0, dmax);
    double theta = INFINITY;
    for (Index i = 0; i < n_; ++i) {
      if (col_[i] > tol) theta = std::min(theta, std::max(xb_[i], 0.0) / col_[i]);
    }
    if (!std::isfinite(theta)) return -1;
    const double band = params_.tie_tolerance * (1.0 + theta);
    Index count = 0;
    for (Index i = 0; i < n_; ++i) {
      if (col_[i] > tol && std::max(xb_[i], 0.0) / col_[i] <= theta + band) {
        if (basis_[i] == Z0()) return i;  // z₀ leaving ends the solve: take it
        ties_[count++] = static_cast<int>(i);
      }
    }
    // Lexicographic tie-break on (B⁻¹)_i / col_i, column by column.
    for (Index j = 0; j < n_ && count > 1; ++j) {
      double best = INFINITY;
      for (Index k = 0; k < count; ++k) best = std::min(best, binv_(ties_[k], j) / col_[ties_[k]]);
      const double jband = params_.tie_tolerance * (1.0 + std::abs(best));
      Index kept = 0;
      for (Index k = 0; k < count; ++k) {
        if (binv_(ties_[k], j) / col_[ties_[k]] <= best + jband) ties_[kept++] = ties_[k];
      }
      count = kept;
    }
    // Numerically indistinguishable rows: the largest pivot is the stable choice.
    Index row = ties_[0];
    for (Index k = 1; k < count; ++k) {
      if (col_[ties_[k]] > col_[row]) row = ties_[k];
    }
    return row;
  }

  /// Pivots variable `entering` (column already in col_) into row r.
  void PivotOn(Index r, int entering) {
    ++pivots_;
    const double piv = col_[r];
    position_[basis_[r]] = -1;
    basis_[r] = entering;
    position_[entering] = static_cast<int>(r);
    Eigen::Map<Eigen::RowVectorXd> row_r(tmp_, n_);
    row_r = binv_.row(r) / piv;
    const double x_r = xb_[r] / piv;
    col_[r] = 0.0;
    binv_.noalias() -= col_ * row_r;
    xb_ -= col_ * x_r;
    binv_.row(r) = row_r;
    xb_[r] = x_r;
  }

  /// One step of iterative refinement of xB: r = q − B xB, xB += B⁻¹ r.
  bool Refine() {
    Eigen::Map<VectorX> res(tmp_, n_);
    res = qw_;
    for (Index i = 0; i < n_; ++i) {
      const int v = basis_[i];
      if (v < n_) {
        res[v] -= xb_[i];
      } else if (v < 2 * n_) {
        res += xb_[i] * mw_.col(v - n_);
      } else {
        res.array() += xb_[i];
      }
    }
    xb_.noalias() += binv_ * res;
    return xb_.allFinite();
  }

  Index n_;
  const LemkeParameters& params_;
  MatrixMap mw_;
  VectorMap qw_;
  MatrixMap binv_;
  MatrixMap lu_;
  VectorMap xb_;
  VectorMap col_;
  double* tmp_;
  int* basis_;
  int* position_;
  int* perm_;
  int* ties_;
  int max_pivots_ = 0;
  int refactor_interval_ = 0;
  int pivots_ = 0;
  int refactorizations_ = 0;
};

bool AllFinite(const ConstMatrixRef& M, const ConstVectorRef& q) {
  return M.allFinite() && q.allFinite();
}

}  // namespace

namespace {

/// dst (+)= lhs · rhs in 32 × 32 output tiles. Eigen's blocked product puts
/// its packing buffers on the heap once they pass 128 KiB (about 40 contacts
/// here); a tile's buffers stay far below, so the product is allocation-free
/// at any size and keeps the speed of the blocked kernel.
template <typename Dst, typename Lhs, typename Rhs>
void TiledProduct(Dst&& dst, const Lhs& lhs, const Rhs& rhs, double alpha, bool accumulate) {
  constexpr Index kTile = 32;
  for (Index j = 0; j < dst.cols(); j += kTile) {
    const Index nj = std::min(kTile, dst.cols() - j);
    for (Index i = 0; i < dst.rows(); i += kTile) {
      const Index ni = std::min(kTile, dst.rows() - i);
      auto out = dst.block(i, j, ni, nj);
      if (!accumulate) out.setZero();
      if (ni == 1 || nj == 1) {  // a matrix-vector product: Eigen's may copy the vector to the heap
        out.noalias() += alpha * lhs.middleRows(i, ni).lazyProduct(rhs.middleCols(j, nj));
      } else {
        out.noalias() += alpha * (lhs.middleRows(i, ni) * rhs.middleCols(j, nj));
      }
    }
  }
}

/// Principal pivot transform of (Mw, qw) on the index set α = {i : z_basic[i]},
/// so that the given basis becomes the all-slack basis of the new problem.
/// Returns false (leaving Mw, qw untouched) when M_αα is singular or badly
/// conditioned.
bool PrincipalPivotTransform(Index n, const std::vector<std::uint8_t>& z_basic, MatrixMap mw,
                             VectorMap qw, std::vector<double>& aux,
                             std::vector<double>& lu, std::vector<double>& binv,
                             std::vector<double>& tmp, std::vector<int>& order,
                             std::vector<int>& perm, std::vector<std::uint8_t>& swapped) {
  Index k = 0;
  for (Index i = 0; i < n; ++i) {
    if (z_basic[i]) order[k++] = static_cast<int>(i);
  }
  Index nb = k;
  for (Index i = 0; i < n; ++i) {
    if (!z_basic[i]) order[nb++] = static_cast<int>(i);
  }
  const Index m = n - k;
  MatrixMap mp(aux.data(), n, n);
  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) mp(i, j) = mw(order[i], order[j]);
  VectorMap qp(tmp.data(), n);
  for (Index i = 0; i < n; ++i) qp[i] = qw[order[i]];

  MatrixMap factor(lu.data(), k, k);
  factor = mp.topLeftCorner(k, k);
  if (internal::LuFactor(factor, perm.data()) < 1e-12) return false;
  MatrixMap ainv(binv.data(), k, k);
  for (Index j = 0; j < k; ++j) {
    auto c = ainv.col(j);
    c.setZero();
    c[j] = 1.0;
    internal::LuSolveInPlace(factor, perm.data(), c, tmp.data() + n);
  }
  if (!ainv.allFinite()) return false;

  auto maa = mp.topLeftCorner(k, k);
  auto mab = mp.topRightCorner(k, m);
  auto mba = mp.bottomLeftCorner(m, k);
  auto mbb = mp.bottomRightCorner(m, m);
  MatrixMap x(mw.data(), k, m);  // mw is rebuilt from mp below
  TiledProduct(x, ainv, mab, 1.0, false);
  VectorMap y(tmp.data() + n, k);
  y.noalias() = ainv * qp.head(k);
  qp.tail(m).noalias() -= mba * y;
  qp.head(k) = -y;
  TiledProduct(mbb, mba, x, -1.0, true);
  mab = -x;
  MatrixMap yba(lu.data(), m, k);
  TiledProduct(yba, mba, ainv, 1.0, false);
  mba = yba;
  maa = ainv;

  for (Index j = 0; j < n; ++j)
    for (Index i = 0; i < n; ++i) mw(order[i], order[j]) = mp(i, j);
  for (Index i = 0; i < n; ++i) qw[order[i]] = qp[i];
  for (Index i = 0; i < n; ++i) swapped[i] = z_basic[i];
  return true;
}

}  // namespace

namespace {

/// The point of the complementary basis {z_i basic : z_basic[i]} on the
/// original problem: z_α = −M_αα⁻¹ q_α, z_β = 0. Returns false when M_αα is
/// singular or badly conditioned, or z_α has a negative entry; the caller
/// still has to check w = M z + q ≥ 0.
bool PointOfBasis(const ConstMatrixRef& M, const ConstVectorRef& q,
                  const std::vector<std::uint8_t>& z_basic, std::vector<double>& lu,
                  std::vector<int>& order, std::vector<int>& perm, std::vector<double>& tmp,
                  Eigen::Ref<VectorX> z) {
  const Index n = q.size();
  Index k = 0;
  for (Index i = 0; i < n; ++i) {
    if (z_basic[i]) order[k++] = static_cast<int>(i);
  }
  if (k == 0) return false;
  MatrixMap factor(lu.data(), k, k);
  for (Index j = 0; j < k; ++j)
    for (Index i = 0; i < k; ++i) factor(i, j) = M(order[i], order[j]);
  if (internal::LuFactor(factor, perm.data()) < 1e-12) return false;
  VectorMap z_alpha(tmp.data(), k);
  for (Index i = 0; i < k; ++i) z_alpha[i] = -q[order[i]];
  internal::LuSolveInPlace(factor, perm.data(), z_alpha, tmp.data() + k);
  if (!z_alpha.allFinite() || z_alpha.minCoeff() < 0.0) return false;
  z.setZero();
  for (Index i = 0; i < k; ++i) z[order[i]] = z_alpha[i];
  return true;
}

}  // namespace

LcpResult LemkeSolver::Solve(const ConstMatrixRef& M, const ConstVectorRef& q,
                             const LemkeParameters& params, LcpWorkspace& ws,
                             Eigen::Ref<VectorX> z, LcpBasis* basis) {
  internal::SolveBookkeeping book(z, basis);
  LcpResult& result = book.result();
  const Index n = q.size();
  if (M.rows() != n || M.cols() != n || z.size() != n || n > ws.capacity_ || !AllFinite(M, q)) {
    return book.BadInput(n);
  }
  z.setZero();
  auto finish = [&](LcpStatus status) { return book.Finish(status); };
  if (n == 0 || q.minCoeff() >= 0.0) return book.Trivial(n);

  // Scale to unit max-norm: z = ẑ · q_scale / m_scale, w = ŵ · q_scale.
  const double m_scale = std::max(M.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
  const double q_scale = q.cwiseAbs().maxCoeff();
  MatrixMap mw(ws.mw_.data(), n, n);
  VectorMap qw(ws.qw_.data(), n);
  VectorMap w(ws.col_.data(), n);  // col_ is free once pivoting is over
  // z (filled by the caller) checked on the original problem; `negativity`
  // is how far below zero the raw z went before it was clamped.
  auto verifies = [&](double negativity) {
    w.noalias() = M * z;
    w += q;
    return book.Verify(w, m_scale, q_scale, negativity, params.verify_tolerance);
  };

  const bool have_warm = basis != nullptr && basis->size == n &&
                         basis->z_basic.size() >= static_cast<std::size_t>(n);
  // Fast path: the previous basis often still solves the problem as it is.
  // One LU of M_αα and an O(n²) check decide, before the O(n² k) transform.
  if (have_warm && PointOfBasis(M, q, basis->z_basic, ws.lu_, ws.order_, ws.perm_, ws.tmp_, z) &&
      verifies(0.0)) {
    result.warm_start = WarmStart::kAccepted;
    return finish(LcpStatus::kSolved);  // the basis stays as it was
  }
  bool warm = have_warm;
  LemkeParameters narrow = params;
  narrow.tie_tolerance *= kNarrowTieFactor;
  for (int attempt = 0; attempt < 3; ++attempt) {
    mw = M / m_scale;
    qw = q / q_scale;
    std::fill(ws.swapped_.begin(), ws.swapped_.begin() + n, 0);
    result.warm_start = have_warm ? WarmStart::kRejected : WarmStart::kNone;
    if (warm) {
      if (PrincipalPivotTransform(n, basis->z_basic, mw, qw, ws.aux_, ws.lu_, ws.binv_,
                                  ws.tmp_, ws.order_, ws.perm_, ws.swapped_)) {
        result.warm_start = WarmStart::kAccepted;
      } else {
        mw = M / m_scale;
        qw = q / q_scale;
      }
    }
    Pivoting lemke(n, result.narrowed_ties ? narrow : params, ws.mw_, ws.qw_, ws.binv_, ws.lu_,
                   ws.xb_, ws.col_, ws.tmp_, ws.basis_, ws.position_, ws.perm_, ws.ties_);
    LcpStatus status = lemke.Run();
    result.pivots += lemke.pivots();
    for (int check = 0; status == LcpStatus::kSolved && check < 2; ++check) {
      // Back to the original variables: where the warm start swapped roles,
      // z_i is the transformed w_i.
      double negativity = 0.0;
      for (Index i = 0; i < n; ++i) {
        const double zi = ws.swapped_[i] ? lemke.Value(lemke.Var(i)) : lemke.Value(lemke.ZVar(i));
        negativity = std::max(negativity, -zi);
        z[i] = std::max(zi, 0.0) * (q_scale / m_scale);
      }
      if (verifies(negativity)) {
        result.refactorizations += lemke.refactorizations();
        if (basis) {
          basis->z_basic.resize(n);
          for (Index i = 0; i < n; ++i) {
            basis->z_basic[i] = ws.swapped_[i] ? lemke.IsBasic(lemke.Var(i)) : lemke.IsBasic(lemke.ZVar(i));
          }
          basis->size = n;
        }
        return finish(LcpStatus::kSolved);
      }
      // A fresh factorization of the final basis, then one more check.
      status = (check == 0 && lemke.Refactor()) ? LcpStatus::kSolved : LcpStatus::kNumericalFailure;
    }
    result.refactorizations += lemke.refactorizations();
    if (warm) {
      warm = false;  // the warm path failed: retry cold once
      continue;
    }
    if (status != LcpStatus::kNumericalFailure || result.narrowed_ties) return finish(status);
    result.narrowed_ties = true;  // and once more with a narrower tie band
  }
  return finish(LcpStatus::kNumericalFailure);
}

}  // namespace stance::lcp

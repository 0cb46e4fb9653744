// Lemke's algorithm on w = U Vᵀ z + q with a compact basis. See
// low_rank_lemke.hpp and docs/solver.md.
#include "stance/lcp/low_rank_lemke.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dense_lu.hpp"
#include "solve_bookkeeping.hpp"

namespace stance::lcp {

LowRankLcpWorkspace::LowRankLcpWorkspace(Index capacity, Index max_rank)
    : capacity_(capacity),
      max_rank_(max_rank),
      u_(capacity * max_rank),
      q_(capacity),
      d_(capacity),
      b_(capacity),
      wval_(capacity),
      wdir_(capacity),
      block_((max_rank + 1) * (max_rank + 1)),
      raw_((max_rank + 1) * (max_rank + 1)),
      cval_(max_rank + 1),
      cdir_(max_rank + 1),
      small_(4 * (max_rank + 1)),
      lex_(capacity + max_rank + 1),
      perm_(max_rank + 1),
      rows_(max_rank + 1),
      cols_(max_rank + 1),
      row_pos_(capacity),
      ties_(capacity + max_rank + 1),
      tie_map_(capacity + max_rank + 1),
      lex_columns_(capacity + 2 * (max_rank + 1)),
      w_basic_(capacity) {}

/// One run of Lemke's algorithm on the scaled problem held by the workspace.
/// Variables: w_i = i, z_i = n + i, z₀ = 2n. A basic variable lives in a
/// slot: slot i < n is the slack w_i (when basic), slot n + b is the b-th
/// structural column (cols_[b]).
class LowRankPivoting {
 public:
  LowRankPivoting(Index n, Index r, const ConstMatrixRef& V, const LemkeParameters& params,
                  LowRankLcpWorkspace& ws)
      : n_(n),
        r_(r),
        kmax_(r + 1),
        V_(V),
        params_(params),
        ws_(ws),
        U_(ws.u_.data(), n, r),
        q_(ws.q_.data(), n),
        d_(ws.d_.data(), n),
        wval_(ws.wval_.data(), n),
        wdir_(ws.wdir_.data(), n) {
    max_pivots_ = params.max_pivots > 0 ? params.max_pivots : static_cast<int>(20 * n + 100);
  }

  /// Starts from the all-slack basis, or from the complementary basis
  /// `z_basic` when given. Returns false when that basis is too large for the
  /// rank or singular (the caller then starts cold).
  bool Start(const std::uint8_t* z_basic) {
    k_ = 0;
    for (Index i = 0; i < n_; ++i) ws_.w_basic_[i] = 1, ws_.row_pos_[i] = -1;
    if (z_basic != nullptr) {
      for (Index i = 0; i < n_; ++i) {
        if (!z_basic[i]) continue;
        if (k_ == r_) return false;  // more basic z's than the rank allows: singular
        ws_.w_basic_[i] = 0;
        ws_.rows_[k_] = static_cast<int>(i);
        ws_.row_pos_[i] = static_cast<int>(k_);
        ws_.cols_[k_] = ZVar(i);
        ++k_;
      }
    }
    d_.setOnes();  // not used by the structural columns until z₀ is basic
    for (Index a = 0; a < k_; ++a) RawRow(a);
    return Factor();
  }

  /// Runs Lemke from the basis set by Start(). Returns kSolved with a
  /// complementary basis (z₀ nonbasic), or the failure.
  LcpStatus Run() {
    if (!Values()) return LcpStatus::kNumericalFailure;
    double lowest = INFINITY, highest = 0.0;
    for (Index s = 0; s < Slots(); ++s) {
      if (IsSlot(s)) lowest = std::min(lowest, Value(s)), highest = std::max(highest, Value(s));
    }
    // The starting basis is complementary: it solves the problem when its
    // values are non-negative up to rounding (a warm basis on a degenerate
    // problem has many zero values that come out as ±1e-17). The caller's
    // verification on the original problem has the last word. Entering z₀
    // on such noise would pivot on noise.
    if (lowest >= -params_.verify_tolerance * (1.0 + highest)) return LcpStatus::kSolved;

    // Covering vector d = B₀·1, so that B₀⁻¹ d = 1 (d = 1 for the all-slack
    // basis): d = 1_W − U Σ_{z_j ∈ S} V_j.
    Eigen::Map<VectorX> vsum(ws_.small_.data(), r_);
    vsum.setZero();
    for (Index c = 0; c < k_; ++c) vsum += V_.row(ws_.cols_[c] - n_).transpose();
    d_.noalias() = -U_ * vsum;
    for (Index i = 0; i < n_; ++i) {
      if (ws_.w_basic_[i]) d_[i] += 1.0;
    }
    // z₀ enters with direction B₀⁻¹(−d) = −1: the lexicographically most
    // negative row leaves.
    Index count = 0;
    for (Index s = 0; s < Slots(); ++s) {
      if (IsSlot(s) && Value(s) <= lowest + params_.tie_tolerance * (1.0 + std::abs(lowest))) {
        ws_.ties_[count++] = static_cast<int>(s);
      }
    }
    const Index first = LexicographicMinimum(count, /*divide_by_direction=*/false);
    int leaving = VarAt(first);
    if (!PivotOn(first, Z0(), /*step=*/false)) return LcpStatus::kNumericalFailure;
    int entering = Complement(leaving);

    while (true) {
      if (pivots_ >= max_pivots_) return LcpStatus::kPivotCap;
      Direction(entering);
      const Index slot = RatioTest();
      if (slot < 0) return LcpStatus::kRayTermination;
      leaving = VarAt(slot);
      if (!PivotOn(slot, entering, /*step=*/true)) return LcpStatus::kNumericalFailure;
      if (leaving == Z0() || ArtificialIsNegligible()) {
        return Values() ? LcpStatus::kSolved : LcpStatus::kNumericalFailure;  // exact, for Solution()
      }
      entering = Complement(leaving);
    }
  }

  /// z (scaled) of the current basis, negatives clamped; returns how far
  /// below zero the raw values went.
  double Solution(Eigen::Ref<VectorX> z) const {
    z.setZero();
    double negativity = 0.0;
    for (Index c = 0; c < k_; ++c) {
      const int v = ws_.cols_[c];
      if (v == Z0()) continue;
      negativity = std::max(negativity, -ws_.cval_[c]);
      z[v - n_] = std::max(ws_.cval_[c], 0.0);
    }
    return negativity;
  }

  /// Flags of the basic z's of the current (complementary) basis.
  void BasisFlags(std::vector<std::uint8_t>& z_basic) const {
    z_basic.assign(n_, 0);
    for (Index c = 0; c < k_; ++c) {
      if (ws_.cols_[c] != Z0()) z_basic[ws_.cols_[c] - n_] = 1;
    }
  }

  int pivots() const { return pivots_; }
  int refactorizations() const { return refactorizations_; }

 private:
  int ZVar(Index i) const { return static_cast<int>(n_ + i); }
  int Z0() const { return static_cast<int>(2 * n_); }
  int Complement(int v) const { return v < n_ ? v + static_cast<int>(n_) : v - static_cast<int>(n_); }
  Index Slots() const { return n_ + k_; }
  bool IsSlot(Index s) const { return s >= n_ || ws_.w_basic_[s]; }
  double Value(Index s) const { return s < n_ ? wval_[s] : ws_.cval_[s - n_]; }
  double Dir(Index s) const { return s < n_ ? wdir_[s] : ws_.cdir_[s - n_]; }
  int VarAt(Index s) const { return s < n_ ? static_cast<int>(s) : ws_.cols_[s - n_]; }

  /// True when z₀ is basic at a value that is zero up to rounding. The basic
  /// point is then a solution already (every pair but the missing one is
  /// complementary, and that one has both members nonbasic). Degenerate
  /// contact LCPs get there: z₀ misses the ratio-test tie by a rounding
  /// error, stays basic at 1e-15, and its column turns to noise; pivoting on
  /// would end on a false ray. The caller verifies the point.
  bool ArtificialIsNegligible() const {
    double highest = 0.0, artificial = INFINITY;
    for (Index c = 0; c < k_; ++c) {
      if (ws_.cols_[c] == Z0()) artificial = ws_.cval_[c];
      highest = std::max(highest, std::abs(ws_.cval_[c]));
    }
    return artificial <= params_.verify_tolerance * 1e-3 * (1.0 + highest);
  }

  /// Entry (i, ·) of the structural column of variable v (z_j or z₀) in
  /// [I, −M, −d].
  double Structural(Index i, int v) const {
    return v == Z0() ? -d_[i] : -U_.row(i).dot(V_.row(v - n_));
  }

  /// Entry (a, c) of the k × k block of B on the rows whose slack is
  /// nonbasic, unfactored; kept across pivots (leading dimension r + 1), so
  /// that a pivot recomputes one row or column of it, not all k².
  double& Raw(Index a, Index c) { return ws_.raw_[static_cast<std::size_t>(a + c * kmax_)]; }
  void RawRow(Index a) {
    for (Index c = 0; c < k_; ++c) Raw(a, c) = Structural(ws_.rows_[a], ws_.cols_[c]);
  }
  void RawColumn(Index c) {
    for (Index a = 0; a < k_; ++a) Raw(a, c) = Structural(ws_.rows_[a], ws_.cols_[c]);
  }

  /// Factors the block. False when it is (numerically) singular.
  bool Factor() {
    ++refactorizations_;
    Eigen::Map<MatrixX> block(ws_.block_.data(), k_, k_);
    for (Index c = 0; c < k_; ++c)
      for (Index a = 0; a < k_; ++a) block(a, c) = Raw(a, c);
    return k_ == 0 || internal::LuFactor(block, ws_.perm_.data()) >= 1e-13;
  }

  /// Solves B x = b for its structural part: xc holds b on the block rows
  /// (rows_) and becomes x on the structural columns. Returns in t (r) the
  /// sum Σ_c x_c V_c over the basic z's and in x0 z₀'s entry, from which the
  /// slack part follows: x_W = b_W − Σ_c column_c,W x_c = b_W + U t + d x₀.
  bool SolveStructural(double* xc_data, Eigen::Map<VectorX>& t, double& x0) {
    Eigen::Map<VectorX> xc(xc_data, k_);
    const Eigen::Map<const MatrixX> block(ws_.block_.data(), k_, k_);
    if (k_ > 0) internal::LuSolveInPlace(block, ws_.perm_.data(), xc, ws_.small_.data());
    t.setZero();
    x0 = 0.0;
    for (Index c = 0; c < k_; ++c) {
      const int v = ws_.cols_[c];
      if (v == Z0()) {
        x0 = xc[c];
      } else {
        t += xc[c] * V_.row(v - n_).transpose();
      }
    }
    return xc.allFinite() && std::isfinite(x0);
  }

  /// Basic values x_B = B⁻¹ q, recomputed from scratch (no drift). O(k² + n r).
  bool Values() {
    double* xc = ws_.cval_.data();
    for (Index a = 0; a < k_; ++a) xc[a] = q_[ws_.rows_[a]];
    Eigen::Map<VectorX> t(ws_.small_.data() + kmax_, r_);
    double x0;
    const bool finite = SolveStructural(xc, t, x0);
    wval_ = q_;
    wval_.noalias() += U_ * t;
    if (x0 != 0.0) wval_ += x0 * d_;
    return finite;
  }

  /// Direction B⁻¹ a_v of the entering variable v: a slack's e_v, a z's
  /// −U V_vᵀ, z₀'s −d. One product with U (O(n r)): for a z, b_W + U t =
  /// U (t − V_vᵀ) and only b's block rows are formed.
  void Direction(int v) {
    double* xc = ws_.cdir_.data();
    const int* rows = ws_.rows_.data();
    for (Index a = 0; a < k_; ++a) {
      const Index i = rows[a];
      xc[a] = v < n_ ? (i == v ? 1.0 : 0.0)
              : v < 2 * n_ ? -U_.row(i).dot(V_.row(v - n_))
                           : -d_[i];
    }
    Eigen::Map<VectorX> t(ws_.small_.data() + kmax_, r_);
    double x0;
    SolveStructural(xc, t, x0);
    if (v >= n_ && v < 2 * n_) t -= V_.row(v - n_).transpose();
    wdir_.noalias() = U_ * t;
    if (v == Z0()) x0 -= 1.0;
    if (x0 != 0.0) wdir_ += x0 * d_;
    // A slack's e_v adds nothing here: an entering slack's row is a block
    // row. Those rows carry no basic slack: 0 keeps RatioTest() off them.
    for (Index a = 0; a < k_; ++a) wdir_[rows[a]] = 0.0;
  }

  /// Lexicographic minimum-ratio test over the basic variables with a
  /// positive direction entry. Returns the leaving slot, or -1 for ray
  /// termination. The slack loops need no basic-slack test: Direction()
  /// leaves 0 on the rows whose slack is nonbasic, which never pass
  /// `Dir > tol`.
  Index RatioTest() {
    const double* wv = wval_.data();
    const double* wd = wdir_.data();
    const double* cv = ws_.cval_.data();
    const double* cd = ws_.cdir_.data();
    double dmax = 0.0;
    for (Index i = 0; i < n_; ++i) dmax = std::max(dmax, std::abs(wd[i]));
    for (Index c = 0; c < k_; ++c) dmax = std::max(dmax, std::abs(cd[c]));
    const double tol = params_.pivot_tolerance * std::max(1.0, dmax);
    double theta = INFINITY;
    for (Index i = 0; i < n_; ++i) {
      if (wd[i] > tol) theta = std::min(theta, std::max(wv[i], 0.0) / wd[i]);
    }
    for (Index c = 0; c < k_; ++c) {
      if (cd[c] > tol) theta = std::min(theta, std::max(cv[c], 0.0) / cd[c]);
    }
    if (!std::isfinite(theta)) return -1;
    const double bound = theta + params_.tie_tolerance * (1.0 + theta);
    for (Index c = 0; c < k_; ++c) {  // z₀ leaving ends the solve: take it
      if (ws_.cols_[c] == Z0() && cd[c] > tol && std::max(cv[c], 0.0) / cd[c] <= bound) return n_ + c;
    }
    Index count = 0;
    for (Index i = 0; i < n_; ++i) {
      if (wd[i] > tol && std::max(wv[i], 0.0) / wd[i] <= bound) ws_.ties_[count++] = static_cast<int>(i);
    }
    for (Index c = 0; c < k_; ++c) {
      if (cd[c] > tol && std::max(cv[c], 0.0) / cd[c] <= bound) ws_.ties_[count++] = static_cast<int>(n_ + c);
    }
    return LexicographicMinimum(count, /*divide_by_direction=*/true);
  }

  /// Among the `count` slots in ties_, the one whose row of B⁻¹ (divided by
  /// its direction entry when asked) is lexicographically smallest, column
  /// by column: the classical perturbation q + (ε, ε², …). Numerically
  /// indistinguishable rows go to the largest direction entry.
  ///
  /// Only the block rows' columns and the tied slacks' own columns hold
  /// nonzeros of these rows (B⁻¹ is the identity on the other slack rows), so
  /// the test visits just those, in order, and computes a column only when it
  /// gets there with candidates left: most ties are settled by the first one
  /// or two. Column a of the block rows: x = C⁻¹e_a (C the structural block),
  /// then a tied slack row i reads −column(i)·x = U_i·(Σ_c x_c V_c) + d_i x₀
  /// and a structural slot c reads x_c.
  Index LexicographicMinimum(Index count, bool divide_by_direction) {
    if (count == 1) return ws_.ties_[0];
    // small_: [0, k) is SolveStructural's LU scratch.
    double* x = ws_.small_.data() + kmax_;                         // C⁻¹e_a (k)
    Eigen::Map<VectorX> vx(ws_.small_.data() + 2 * kmax_, r_);   // Σ_c x_c V_c
    double* value = ws_.lex_.data();                               // per candidate
    // `map` compacts the surviving candidates (indices into ties_).
    int* map = ws_.tie_map_.data();
    Index live = count;
    for (Index t = 0; t < count; ++t) map[t] = static_cast<int>(t);
    int* columns = ws_.lex_columns_.data();
    Index ncols = 0;
    for (Index a = 0; a < k_; ++a) columns[ncols++] = ws_.rows_[a];
    for (Index t = 0; t < count; ++t) {
      if (ws_.ties_[t] < n_) columns[ncols++] = ws_.ties_[t];
    }
    std::sort(columns, columns + ncols);
    ncols = std::unique(columns, columns + ncols) - columns;
    for (Index c = 0; c < ncols && live > 1; ++c) {
      const Index j = columns[c];
      const int a = ws_.row_pos_[j];
      double x0 = 0.0;
      if (a >= 0) {
        for (Index i = 0; i < k_; ++i) x[i] = i == a ? 1.0 : 0.0;
        SolveStructural(x, vx, x0);
      }
      double best = INFINITY;
      for (Index t = 0; t < live; ++t) {
        const Index s = ws_.ties_[map[t]];
        double e;
        if (a < 0) {
          e = s == j ? 1.0 : 0.0;
        } else if (s < n_) {
          e = U_.row(s).dot(vx) + d_[s] * x0;
        } else {
          e = x[s - n_];
        }
        if (divide_by_direction) e /= Dir(s);
        value[t] = e;
        best = std::min(best, e);
      }
      const double jband = params_.tie_tolerance * (1.0 + std::abs(best));
      Index kept = 0;
      for (Index t = 0; t < live; ++t) {
        if (value[t] <= best + jband) map[kept++] = map[t];
      }
      live = kept;
    }
    Index row = ws_.ties_[map[0]];
    for (Index t = 1; t < live; ++t) {
      const Index s = ws_.ties_[map[t]];
      if (std::abs(Dir(s)) > std::abs(Dir(row))) row = s;
    }
    return row;
  }

  /// Replaces the variable in `slot` by `entering`, refactors, updates the
  /// values. False on a singular basis or a full block.
  ///
  /// step: the basic values move along the entering direction (the one
  /// Direction() left) by the ratio-test step, O(n + k), instead of being
  /// solved for again, O(n r); every kExactEvery pivots, and without a
  /// direction (z₀'s first entry), they are recomputed from scratch.
  bool PivotOn(Index slot, int entering, bool step) {
    ++pivots_;
    double theta = 0.0;
    step = step && pivots_ % kExactEvery != 0;
    if (step) {
      theta = std::max(Value(slot), 0.0) / Dir(slot);
      const double* wd = wdir_.data();
      double* wv = wval_.data();
      for (Index i = 0; i < n_; ++i) wv[i] -= theta * wd[i];  // 0 on the block rows
      for (Index c = 0; c < k_; ++c) ws_.cval_[c] -= theta * ws_.cdir_[c];
    }
    int* rows = ws_.rows_.data();
    int* cols = ws_.cols_.data();
    int* pos = ws_.row_pos_.data();
    const bool enters_slack = entering < n_;
    if (slot < n_) {  // w_i leaves: row i joins the block rows
      const Index i = slot;
      ws_.w_basic_[i] = 0;
      if (enters_slack) {
        const Index j = entering;
        ws_.w_basic_[j] = 1;
        rows[pos[j]] = static_cast<int>(i);
        pos[i] = pos[j];
        pos[j] = -1;
        RawRow(pos[i]);
        wval_[j] = theta;
      } else {
        if (k_ == kmax_) return false;
        rows[k_] = static_cast<int>(i);
        pos[i] = static_cast<int>(k_);
        cols[k_] = entering;
        ws_.cval_[k_] = theta;
        ++k_;
        RawRow(k_ - 1);
        RawColumn(k_ - 1);
      }
    } else {  // a structural variable leaves
      const Index c = slot - n_;
      if (enters_slack) {
        const Index j = entering;
        ws_.w_basic_[j] = 1;
        const Index a = pos[j];
        pos[j] = -1;
        const Index last = k_ - 1;
        // Row a and column c leave the block; the last row and column take
        // their places.
        if (a != last) {
          rows[a] = rows[last];
          pos[rows[a]] = static_cast<int>(a);
          for (Index b = 0; b < k_; ++b) Raw(a, b) = Raw(last, b);
        }
        cols[c] = cols[last];
        ws_.cval_[c] = ws_.cval_[last];
        if (c != last) {
          for (Index b = 0; b < last; ++b) Raw(b, c) = Raw(b, last);
        }
        --k_;
        wval_[j] = theta;
      } else {
        cols[c] = entering;
        ws_.cval_[c] = theta;
        RawColumn(c);
      }
    }
    if (!Factor()) return false;
    return step || Values();
  }

  static constexpr int kExactEvery = 16;  ///< pivots between exact basic values
  Index n_, r_, kmax_;
  const ConstMatrixRef& V_;
  const LemkeParameters& params_;
  LowRankLcpWorkspace& ws_;
  MatrixMap U_;
  VectorMap q_, d_, wval_, wdir_;
  Index k_ = 0;
  int max_pivots_ = 0;
  int pivots_ = 0;
  int refactorizations_ = 0;
};

LcpResult LowRankLemkeSolver::Solve(const ConstMatrixRef& U, const ConstMatrixRef& V,
                                    const ConstVectorRef& q, const LemkeParameters& params,
                                    LowRankLcpWorkspace& ws, Eigen::Ref<VectorX> z,
                                    LcpBasis* basis) {
  internal::SolveBookkeeping book(z, basis);
  LcpResult& result = book.result();
  const Index n = q.size(), r = U.cols();
  if (U.rows() != n || V.rows() != n || V.cols() != r || z.size() != n || n > ws.capacity_ ||
      r > ws.max_rank_ || !AllFinite(q)) {
    return book.BadInput(n);
  }
  // Scale: M/m_scale = (U/m_scale) Vᵀ with m_scale = max_i ‖U_i‖ · max_j ‖V_j‖
  // ≥ max |M_ij| (the dense solver's max-norm would cost O(n² r) here), and
  // q/q_scale. z = ẑ · q_scale / m_scale, w = ŵ · q_scale. The norms are also
  // the finiteness check of U and V: NaN and ±inf propagate into them (so does
  // an entry above about 1e154, too large to scale anyway), and a second pass
  // over the factors cost a fifth of a warm solve.
  const double u_norm = n > 0 ? U.rowwise().norm().maxCoeff<Eigen::PropagateNaN>() : 0.0;
  const double v_norm = n > 0 ? V.rowwise().norm().maxCoeff<Eigen::PropagateNaN>() : 0.0;
  if (!std::isfinite(u_norm) || !std::isfinite(v_norm)) return book.BadInput(n);
  z.setZero();
  auto finish = [&](LcpStatus status) { return book.Finish(status); };
  if (n == 0 || q.minCoeff() >= 0.0) return book.Trivial(n);

  const double m_scale = std::max(u_norm * v_norm, std::numeric_limits<double>::min());
  const double q_scale = q.cwiseAbs().maxCoeff();
  MatrixMap u_scaled(ws.u_.data(), n, r);
  VectorMap q_scaled(ws.q_.data(), n);
  u_scaled = U / m_scale;
  q_scaled = q / q_scale;

  VectorMap w(ws.b_.data(), n);   // b_ is free once pivoting is over
  Eigen::Map<VectorX> vz(ws.small_.data(), r);
  auto verifies = [&](double negativity) {
    vz.noalias() = V.transpose() * z;
    w.noalias() = U * vz;
    w += q;
    return book.Verify(w, m_scale, q_scale, negativity, params.verify_tolerance);
  };

  const bool have_warm = basis != nullptr && basis->size == n &&
                         basis->z_basic.size() >= static_cast<std::size_t>(n);
  // Attempt 0 from the warm basis, 1 cold, 2 cold with a narrower tie band
  // (after a numerical failure of 1, see kNarrowTieFactor).
  LemkeParameters narrow = params;
  narrow.tie_tolerance *= kNarrowTieFactor;
  for (int attempt = have_warm ? 0 : 1; attempt < 3; ++attempt) {
    const bool warm = attempt == 0;
    result.narrowed_ties = attempt == 2;
    LowRankPivoting lemke(n, r, V, result.narrowed_ties ? narrow : params, ws);
    if (warm) {
      result.warm_start = lemke.Start(basis->z_basic.data()) ? WarmStart::kAccepted : WarmStart::kRejected;
      if (result.warm_start == WarmStart::kRejected) continue;
    } else {
      result.warm_start = have_warm ? WarmStart::kRejected : WarmStart::kNone;
      lemke.Start(nullptr);
    }
    LcpStatus status = lemke.Run();
    result.pivots += lemke.pivots();
    result.refactorizations += lemke.refactorizations();
    if (status == LcpStatus::kSolved) {
      const double negativity = lemke.Solution(z);
      z *= q_scale / m_scale;
      if (verifies(negativity)) {
        if (basis) {
          lemke.BasisFlags(basis->z_basic);
          basis->size = n;
        }
        return finish(LcpStatus::kSolved);
      }
      status = LcpStatus::kNumericalFailure;
    }
    if (!warm && (status != LcpStatus::kNumericalFailure || attempt == 2)) return finish(status);
    z.setZero();  // the warm path failed: retry cold; a cold one: narrower ties
  }
  return finish(LcpStatus::kNumericalFailure);
}

}  // namespace stance::lcp

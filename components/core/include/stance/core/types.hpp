// Plain-double linear-algebra vocabulary shared by every stance library.
//
// One scalar type (double), no templates on it: sizes are run-time, and
// per-tick code works on views (Eigen::Map / Eigen::Ref) into workspaces that
// were sized once, so the tick allocates nothing.
#pragma once

#include <Eigen/Core>

namespace stance {

using Index = Eigen::Index;
using VectorX = Eigen::VectorXd;
using MatrixX = Eigen::MatrixXd;
using Vector2 = Eigen::Vector2d;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

using VectorMap = Eigen::Map<VectorX>;
using MatrixMap = Eigen::Map<MatrixX>;
using ConstVectorRef = Eigen::Ref<const VectorX>;
using ConstMatrixRef = Eigen::Ref<const MatrixX>;

/// [r]×: the cross-product matrix, [r]× v = r × v.
inline Matrix3 Skew(const Vector3& r) {
  Matrix3 S;
  S << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
  return S;
}

/// No NaN or ±inf in x. Same answer as Eigen's allFinite(), 4× faster on an
/// 18 × 40 matrix (per-tick input checks): x·0 is ±0 for every finite entry
/// and NaN for ±inf and NaN, and the sum is a vectorized reduction without
/// the per-entry branch of a comparison (IEEE arithmetic; no -ffast-math).
template <typename Derived>
bool AllFinite(const Eigen::DenseBase<Derived>& x) {
  return (x.derived().array() * typename Derived::Scalar(0)).sum() == typename Derived::Scalar(0);
}

}  // namespace stance

// Inertia checks and the nearest valid inertia. See inertia.hpp.
#include "inertia.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cstdio>
#include <limits>
#include <vector>

namespace stance::model {

// std::to_string would print 1e-6 as 0.000001 and 1e-8 as 0.
std::string Num(double x) {
  char text[32];
  std::snprintf(text, sizeof text, "%.4g", x);
  return text;
}

std::string Percent(double fraction) { return Num(100.0 * fraction) + " %"; }

std::string InertiaDefect(const Matrix3& I, Vector3* moments) {
  const Eigen::SelfAdjointEigenSolver<Matrix3> eig(I);
  const Vector3 ev = eig.eigenvalues();  // ascending
  *moments = ev;
  const double scale = std::max(ev.cwiseAbs().maxCoeff(), 1e-12);
  if (ev(0) < -1e-9 * scale) {
    return "inertia is not positive semidefinite (principal moments " + Num(ev(0)) + ", " +
           Num(ev(1)) + ", " + Num(ev(2)) + " kg·m²)";
  }
  if (ev(0) + ev(1) < ev(2) * (1.0 - 1e-3) - 1e-12) {
    return "inertia violates the triangle inequality (principal moments " + Num(ev(0)) + ", " +
           Num(ev(1)) + ", " + Num(ev(2)) + " kg·m²)";
  }
  return "";
}

// The projection onto a convex polyhedral cone, found by trying every set of
// active constraints (6 constraints, 64 sets) and keeping the closest
// feasible point.
Vector3 NearestValidMoments(const Vector3& lambda, double floor) {
  // Rows a of the constraints a·x >= b.
  Eigen::Matrix<double, 6, 3> A;
  A << 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, -1, 1, -1, 1, -1, 1, 1;
  Eigen::Matrix<double, 6, 1> b;
  b << floor, floor, floor, 0, 0, 0;
  const double tol = 1e-12 * std::max(lambda.cwiseAbs().maxCoeff(), floor);
  Vector3 best = Vector3::Constant(floor + lambda.cwiseAbs().maxCoeff());  // feasible fallback
  double best_distance = std::numeric_limits<double>::infinity();
  for (int set = 0; set < 64; ++set) {
    std::vector<int> rows;
    for (int r = 0; r < 6; ++r) {
      if ((set >> r) & 1) rows.push_back(r);
    }
    Vector3 x = lambda;
    if (!rows.empty()) {
      const int n = static_cast<int>(rows.size());
      Eigen::MatrixXd As(n, 3);
      Eigen::VectorXd bs(n);
      for (int i = 0; i < n; ++i) {
        As.row(i) = A.row(rows[static_cast<std::size_t>(i)]);
        bs(i) = b(rows[static_cast<std::size_t>(i)]);
      }
      const Eigen::MatrixXd G = As * As.transpose();
      const Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
      if (lu.rank() < n) continue;  // dependent constraints: another set covers it
      x = lambda - As.transpose() * lu.solve(As * lambda - bs);
    }
    if (((A * x - b).array() < -tol).any()) continue;
    const double distance = (x - lambda).squaredNorm();
    if (distance < best_distance) {
      best_distance = distance;
      best = x;
    }
  }
  return best;
}

}  // namespace stance::model

#include "stance/reference/reference_result.hpp"

#include <algorithm>
#include <cmath>

namespace stance::reference {

const char* ToString(ReferenceStatus status) {
  switch (status) {
    case ReferenceStatus::kSolved:
      return "solved";
    case ReferenceStatus::kAcceptable:
      return "acceptable";
    case ReferenceStatus::kInfeasible:
      return "infeasible";
    case ReferenceStatus::kIterationLimit:
      return "iteration_limit";
    case ReferenceStatus::kFailed:
      return "failed";
    case ReferenceStatus::kBadInput:
      return "bad_input";
  }
  return "unknown";
}

double MaxViolation(const contact::DenseQp& qp, const VectorX& x) {
  double violation = 0.0;
  if (qp.A.rows() > 0) violation = std::max(violation, (qp.b - qp.A * x).maxCoeff());
  if (qp.nonnegative && x.size() > 0) violation = std::max(violation, -x.minCoeff());
  return violation;
}

std::string ValidateQp(const contact::DenseQp& qp) {
  const Index m = qp.H.rows();
  auto count = [](const char* what, Index expected, Index got) {
    return std::string(what) + ": expected " + std::to_string(expected) + ", got " +
           std::to_string(got);
  };
  if (qp.H.cols() != m) return count("H columns", m, qp.H.cols());
  if (qp.c.size() != m) return count("c entries", m, qp.c.size());
  if (qp.A.rows() > 0 && qp.A.cols() != m) return count("A columns", m, qp.A.cols());
  if (qp.b.size() != qp.A.rows()) return count("b entries", qp.A.rows(), qp.b.size());
  if (!qp.H.allFinite() || !qp.c.allFinite() || !qp.A.allFinite() || !qp.b.allFinite()) {
    return "QP data contain NaN or infinity";
  }
  return {};
}

void Evaluate(const contact::DenseQp& qp, ReferenceResult& result) {
  if (result.x.size() != qp.variables() || !result.x.allFinite()) {
    result.status = ReferenceStatus::kFailed;
    result.objective = std::nan("");
    result.max_violation = INFINITY;
    return;
  }
  result.objective = qp.Objective(result.x);
  result.max_violation = MaxViolation(qp, result.x);
}

}  // namespace stance::reference

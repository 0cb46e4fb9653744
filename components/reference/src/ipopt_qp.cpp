#include "stance/reference/ipopt_qp.hpp"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <sstream>
#include <vector>

#include "stance/core/clock.hpp"

namespace stance::reference {
namespace {

using IpIndex = Ipopt::Index;
using IpNumber = Ipopt::Number;

/// Ipopt's "no bound" (nlp_upper_bound_inf default is 1e19).
constexpr IpNumber kNoBound = 2e19;

const char* ReturnName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    default:
      return "Ipopt_Internal_Error";
  }
}

ReferenceStatus ToReferenceStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return ReferenceStatus::kSolved;
    case Ipopt::Solved_To_Acceptable_Level:
      return ReferenceStatus::kAcceptable;
    case Ipopt::Infeasible_Problem_Detected:
      return ReferenceStatus::kInfeasible;
    case Ipopt::Maximum_Iterations_Exceeded:
      return ReferenceStatus::kIterationLimit;
    default:
      return ReferenceStatus::kFailed;
  }
}

/// The convex QP as an Ipopt TNLP. Holds a reference to the QP and writes the
/// final iterate into `x_out`.
class QpTnlp : public Ipopt::TNLP {
 public:
  QpTnlp(const contact::DenseQp& qp, VectorX& x_out) : qp_(qp), x_out_(x_out) {
    const Index m = qp.variables();
    for (Index j = 0; j < m; ++j) {
      for (Index i = j; i < m; ++i) {
        if (qp.H(i, j) != 0.0) {
          h_row_.push_back(static_cast<IpIndex>(i));
          h_col_.push_back(static_cast<IpIndex>(j));
        }
      }
    }
    for (Index i = 0; i < qp.A.rows(); ++i) {
      for (Index j = 0; j < m; ++j) {
        if (qp.A(i, j) != 0.0) {
          a_row_.push_back(static_cast<IpIndex>(i));
          a_col_.push_back(static_cast<IpIndex>(j));
        }
      }
    }
    const double hmax = m > 0 ? qp.H.cwiseAbs().maxCoeff() : 0.0;
    const double cmax = m > 0 ? qp.c.cwiseAbs().maxCoeff() : 0.0;
    const double fmax = std::max(hmax, cmax);
    obj_scaling_ = fmax > 0.0 ? 1.0 / fmax : 1.0;
  }

  bool get_nlp_info(IpIndex& n, IpIndex& m, IpIndex& nnz_jac_g, IpIndex& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<IpIndex>(qp_.variables());
    m = static_cast<IpIndex>(qp_.A.rows());
    nnz_jac_g = static_cast<IpIndex>(a_row_.size());
    nnz_h_lag = static_cast<IpIndex>(h_row_.size());
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(IpIndex n, IpNumber* x_l, IpNumber* x_u, IpIndex m, IpNumber* g_l,
                       IpNumber* g_u) override {
    for (IpIndex j = 0; j < n; ++j) {
      x_l[j] = qp_.nonnegative ? 0.0 : -kNoBound;
      x_u[j] = kNoBound;
    }
    for (IpIndex i = 0; i < m; ++i) {
      g_l[i] = qp_.b(i);
      g_u[i] = kNoBound;
    }
    return true;
  }

  bool get_scaling_parameters(IpNumber& obj_scaling, bool& use_x_scaling, IpIndex /*n*/,
                              IpNumber* /*x_scaling*/, bool& use_g_scaling, IpIndex m,
                              IpNumber* g_scaling) override {
    obj_scaling = obj_scaling_;
    use_x_scaling = false;
    use_g_scaling = true;
    for (IpIndex i = 0; i < m; ++i) {
      const double row = qp_.A.row(i).cwiseAbs().maxCoeff();
      g_scaling[i] = row > 0.0 ? 1.0 / row : 1.0;
    }
    return true;
  }

  bool get_starting_point(IpIndex n, bool init_x, IpNumber* x, bool init_z, IpNumber*, IpNumber*,
                          IpIndex, bool init_lambda, IpNumber*) override {
    if (init_z || init_lambda) return false;
    if (init_x) std::fill(x, x + n, 0.0);
    return true;
  }

  bool eval_f(IpIndex n, const IpNumber* x, bool, IpNumber& obj_value) override {
    const Eigen::Map<const VectorX> xv(x, n);
    obj_value = 0.5 * xv.dot(qp_.H * xv) + qp_.c.dot(xv);
    return true;
  }

  bool eval_grad_f(IpIndex n, const IpNumber* x, bool, IpNumber* grad_f) override {
    const Eigen::Map<const VectorX> xv(x, n);
    Eigen::Map<VectorX>(grad_f, n) = qp_.H * xv + qp_.c;
    return true;
  }

  bool eval_g(IpIndex n, const IpNumber* x, bool, IpIndex m, IpNumber* g) override {
    const Eigen::Map<const VectorX> xv(x, n);
    if (m > 0) Eigen::Map<VectorX>(g, m) = qp_.A * xv;
    return true;
  }

  bool eval_jac_g(IpIndex, const IpNumber*, bool, IpIndex, IpIndex nele_jac, IpIndex* iRow,
                  IpIndex* jCol, IpNumber* values) override {
    if (values == nullptr) {
      std::copy(a_row_.begin(), a_row_.end(), iRow);
      std::copy(a_col_.begin(), a_col_.end(), jCol);
    } else {
      for (IpIndex e = 0; e < nele_jac; ++e) values[e] = qp_.A(a_row_[e], a_col_[e]);
    }
    return true;
  }

  bool eval_h(IpIndex, const IpNumber*, bool, IpNumber obj_factor, IpIndex, const IpNumber*, bool,
              IpIndex nele_hess, IpIndex* iRow, IpIndex* jCol, IpNumber* values) override {
    if (values == nullptr) {
      std::copy(h_row_.begin(), h_row_.end(), iRow);
      std::copy(h_col_.begin(), h_col_.end(), jCol);
    } else {
      for (IpIndex e = 0; e < nele_hess; ++e) values[e] = obj_factor * qp_.H(h_row_[e], h_col_[e]);
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, IpIndex n, const IpNumber* x, const IpNumber*,
                         const IpNumber*, IpIndex, const IpNumber*, const IpNumber*, IpNumber,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_out_ = Eigen::Map<const VectorX>(x, n);
  }

 private:
  const contact::DenseQp& qp_;
  VectorX& x_out_;
  std::vector<IpIndex> h_row_, h_col_, a_row_, a_col_;
  double obj_scaling_ = 1.0;
};

}  // namespace

struct IpoptQpSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  bool initialized = false;
  std::string init_error;
};

IpoptQpSolver::IpoptQpSolver(const IpoptParameters& params) : impl_(std::make_unique<Impl>()) {
  // No console journal at all: nothing can reach stdout.
  impl_->app = new Ipopt::IpoptApplication(/*create_console_out=*/false);
  Ipopt::OptionsList& o = *impl_->app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetNumericValue("tol", params.tolerance);
  o.SetNumericValue("acceptable_tol", params.acceptable_tolerance);
  o.SetNumericValue("constr_viol_tol", params.constraint_tolerance);
  o.SetNumericValue("compl_inf_tol", params.complementarity_tolerance);
  o.SetIntegerValue("max_iter", params.max_iterations);
  o.SetStringValue("mu_strategy", params.mu_strategy);
  o.SetStringValue("nlp_scaling_method", "user-scaling");
  o.SetStringValue("hessian_constant", "yes");
  o.SetStringValue("jac_c_constant", "yes");
  o.SetStringValue("jac_d_constant", "yes");
  o.SetStringValue("linear_solver", "mumps");
  // Ipopt relaxes every bound by 1e-8·max(1, |bound|) by default: on Phase I
  // (bounds ~1e-2 m/s) that is a visible error, so the bounds are kept exact.
  o.SetNumericValue("bound_relax_factor", 0.0);
  std::istringstream no_options_file;
  const Ipopt::ApplicationReturnStatus s = impl_->app->Initialize(no_options_file);
  impl_->initialized = s == Ipopt::Solve_Succeeded;
  if (!impl_->initialized) impl_->init_error = std::string("Initialize: ") + ReturnName(s);
}

IpoptQpSolver::~IpoptQpSolver() = default;

ReferenceResult IpoptQpSolver::Solve(const contact::DenseQp& qp) {
  const Stopwatch watch;
  ReferenceResult result;
  const std::string bad = ValidateQp(qp);
  if (!bad.empty() || !impl_->initialized) {
    result.status = ReferenceStatus::kBadInput;
    result.message = bad.empty() ? impl_->init_error : bad;
    result.seconds = watch.Seconds();
    return result;
  }
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = new QpTnlp(qp, result.x);
  const Stopwatch core;
  const Ipopt::ApplicationReturnStatus s = impl_->app->OptimizeTNLP(tnlp);
  result.solver_seconds = core.Seconds();
  result.status = ToReferenceStatus(s);
  result.message = ReturnName(s);
  const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = impl_->app->Statistics();
  if (Ipopt::IsValid(stats)) result.iterations = stats->IterationCount();
  Evaluate(qp, result);
  result.seconds = watch.Seconds();
  return result;
}

}  // namespace stance::reference

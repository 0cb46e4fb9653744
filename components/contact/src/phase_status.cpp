#include "stance/contact/phase_status.hpp"

namespace stance::contact {

const char* ToString(PhaseStatus status) {
  switch (status) {
    case PhaseStatus::kSolved: return "solved";
    case PhaseStatus::kFallback: return "fallback";
    case PhaseStatus::kSolverFailure: return "solver_failure";
    case PhaseStatus::kVerifyFailure: return "verify_failure";
    case PhaseStatus::kBadInput: return "bad_input";
    case PhaseStatus::kSingularInertia: return "singular_inertia";
  }
  return "unknown";
}

}  // namespace stance::contact

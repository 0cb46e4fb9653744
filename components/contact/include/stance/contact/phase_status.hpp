// The outcome of Phase I or Phase II, in a header of its own: actuation and
// the bus's conversions name it without Lemke's headers.
#pragma once

#include <cstdint>

namespace stance::contact {

/// Outcome of a phase. Values travel on the bus: never renumber.
enum class PhaseStatus : std::uint32_t {
  kSolved = 0,          ///< Verified optimum.
  kFallback = 1,        ///< (Phase II only) Phase II failed; Phase I's solution returned.
  kSolverFailure = 2,   ///< The LCP solve failed (see lcp_status).
  kVerifyFailure = 3,   ///< The LCP was solved but the contact solution failed its check.
  kBadInput = 4,        ///< The problem is malformed (see Validate) or exceeds the workspace.
  kSingularInertia = 5, ///< The base block A of M is not positive definite.
};
const char* ToString(PhaseStatus status);

}  // namespace stance::contact

// libFuzzer: a contact-problem file (stance-solve contact) through Phase I
// and Phase II. Bad JSON or a bad problem must be a ContactJsonError (or
// false from ParseJsonText); the solvers must never crash on what passes.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stance/contact/contact_json.hpp"
#include "stance/contact/phase1.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/core/json_text.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stance;
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json j;
  std::string error;
  if (!ParseJsonText(text, j, error)) return 0;
  contact::ContactProblem p;
  try {
    p = contact::ContactProblemFromJson(j, "fuzz");
  } catch (const contact::ContactJsonError&) {
    return 0;
  }
  if (p.nv() > 64 || p.contacts() > 16) return 0;
  for (const contact::Phase1LcpForm form : {contact::Phase1LcpForm::kFactored, contact::Phase1LcpForm::kDense}) {
    contact::Phase1Parameters params;
    params.lcp_form = form;
    contact::Phase1Workspace ws1(p.nv(), p.contacts());
    contact::Phase1Result r1;
    contact::Phase1Solver::Solve(p, params, ws1, r1);
    contact::Phase2Workspace ws2(p.nv(), p.contacts());
    contact::Phase2Result r2;
    contact::Phase2Solver::Solve(p, r1, contact::Phase2Parameters{}, ws2, r2);
    if (r1.status == contact::PhaseStatus::kSolved && !r1.x.allFinite()) __builtin_trap();
    if (r2.status == contact::PhaseStatus::kSolved && !r2.x.allFinite()) __builtin_trap();
  }
  return 0;
}

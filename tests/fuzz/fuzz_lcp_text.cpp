// libFuzzer: the plain LCP reader (stance-solve lcp) and Lemke on what it
// accepts. A malformed file must be an LcpParseError; nothing else may escape.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "stance/lcp/lcp_text.hpp"
#include "stance/lcp/lemke.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace stance;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  lcp::LcpProblem p;
  try {
    p = lcp::ParseLcpText(in, "fuzz");
  } catch (const lcp::LcpParseError&) {
    return 0;
  }
  const Index n = p.q.size();
  if (n > 64) return 0;  // the reader's own limits are its business; Lemke's time is not the point
  lcp::LcpWorkspace ws(n);
  VectorX z(n);
  lcp::LcpBasis basis(n);
  lcp::LemkeSolver::Solve(p.M, p.q, lcp::LemkeParameters{}, ws, z, &basis);
  lcp::LemkeSolver::Solve(p.M, p.q, lcp::LemkeParameters{}, ws, z, &basis);  // warm
  return 0;
}

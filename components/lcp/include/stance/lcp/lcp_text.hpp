// The plain-text LCP format read by `stance-solve lcp FILE`:
//
//     # comment lines start with '#'; blank lines are ignored
//     n                      one positive integer
//     M_11 ... M_1n          n lines: the rows of M
//     ...
//     q_1 ... q_n            one line: q
//
// Numbers are separated by spaces, tabs or commas. Anything after q is an
// error, and so is a row with the wrong count or a token that is not a finite
// number: the message names the source and the line.
#pragma once

#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>

#include "stance/core/types.hpp"

namespace stance::lcp {

/// w = M z + q, z ≥ 0, w ≥ 0, zᵀw = 0.
struct LcpProblem {
  MatrixX M;  ///< (n × n)
  VectorX q;  ///< (n)
};

/// A malformed LCP file. what() reads "SOURCE:LINE: message".
class LcpParseError : public std::runtime_error {
 public:
  LcpParseError(const std::string& source, int line, const std::string& message);
  int line() const { return line_; }

 private:
  int line_;
};

/// Parses the format above; `source` names the input in error messages.
LcpProblem ParseLcpText(std::istream& in, const std::string& source);

/// Opens and parses `path`; an unreadable file is an LcpParseError at line 0.
LcpProblem ReadLcpFile(const std::string& path);

/// Writes `problem` in the same format (17 significant digits), with an
/// optional comment line.
void WriteLcpText(std::ostream& out, const LcpProblem& problem, const std::string& comment = "");

}  // namespace stance::lcp

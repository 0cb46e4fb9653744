#include "stance/lcp/lcp_text.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <vector>

namespace stance::lcp {

LcpParseError::LcpParseError(const std::string& source, int line, const std::string& message)
    : std::runtime_error(source + ":" + std::to_string(line) + ": " + message), line_(line) {}

namespace {

/// Splits a line into finite numbers; throws naming the bad token.
std::vector<double> Numbers(const std::string& text, const std::string& source, int line) {
  std::vector<double> values;
  std::size_t i = 0;
  while (i < text.size()) {
    while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == ',' || text[i] == '\r')) ++i;
    if (i >= text.size()) break;
    std::size_t j = i;
    while (j < text.size() && text[j] != ' ' && text[j] != '\t' && text[j] != ',' && text[j] != '\r') ++j;
    const std::string token = text.substr(i, j - i);
    errno = 0;
    char* end = nullptr;
    const double value = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size() || errno == ERANGE || !std::isfinite(value)) {
      throw LcpParseError(source, line, "'" + token + "' is not a finite number");
    }
    values.push_back(value);
    i = j;
  }
  return values;
}

}  // namespace

LcpProblem ParseLcpText(std::istream& in, const std::string& source) {
  LcpProblem problem;
  std::string text;
  int line = 0;
  long n = -1;
  long rows_read = 0;
  bool have_q = false;
  // The rows as read: memory grows with the file, not with the n it claims
  // (n = 40000 on line 1 used to allocate 12.8 GB at once; fuzz_lcp_text).
  std::vector<double> rows;
  while (std::getline(in, text)) {
    ++line;
    const auto first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    if (have_q) throw LcpParseError(source, line, "unexpected content after q");
    const std::vector<double> values = Numbers(text, source, line);
    if (n < 0) {
      if (values.size() != 1 || values[0] != std::floor(values[0]) || values[0] < 1 || values[0] > 100000) {
        throw LcpParseError(source, line, "expected the size n (one integer, 1..100000)");
      }
      n = static_cast<long>(values[0]);
      continue;
    }
    if (values.size() != static_cast<std::size_t>(n)) {
      const std::string what = rows_read < n ? "row " + std::to_string(rows_read + 1) + " of M" : "q";
      throw LcpParseError(source, line,
                          "expected " + std::to_string(n) + " numbers in " + what + ", got " +
                              std::to_string(values.size()));
    }
    if (rows_read < n) {
      rows.insert(rows.end(), values.begin(), values.end());
      ++rows_read;
    } else {
      problem.q = Eigen::Map<const VectorX>(values.data(), n);
      have_q = true;
    }
  }
  if (n < 0) throw LcpParseError(source, line, "empty input: expected the size n");
  if (!have_q) {
    throw LcpParseError(source, line,
                        rows_read < n ? "end of input after " + std::to_string(rows_read) + " of " +
                                            std::to_string(n) + " rows of M"
                                      : "end of input: expected q");
  }
  // Row-major in the file, column-major in Eigen.
  problem.M = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      rows.data(), n, n);
  return problem;
}

LcpProblem ReadLcpFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw LcpParseError(path, 0, "cannot open file");
  return ParseLcpText(in, path);
}

void WriteLcpText(std::ostream& out, const LcpProblem& problem, const std::string& comment) {
  const auto old = out.precision(std::numeric_limits<double>::max_digits10);
  if (!comment.empty()) out << "# " << comment << "\n";
  const Index n = problem.q.size();
  out << n << "\n";
  for (Index i = 0; i < n; ++i) {
    for (Index j = 0; j < n; ++j) out << (j ? " " : "") << problem.M(i, j);
    out << "\n";
  }
  for (Index j = 0; j < n; ++j) out << (j ? " " : "") << problem.q[j];
  out << "\n";
  out.precision(old);
}

}  // namespace stance::lcp

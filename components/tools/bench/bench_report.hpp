// Statistics and output of stance-bench: one Record per (case, contacts,
// solver, phase), printed as a JSON list or as a table.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace stance::bench {

/// Order statistics of a sample. Median: mean of the two middle values for
/// even counts; p99: nearest rank (the ⌈0.99 N⌉-th smallest value).
struct Summary {
  std::size_t count = 0;
  double min = 0, median = 0, p99 = 0, max = 0, mean = 0;
};
Summary Summarize(std::vector<double> values);

/// One line of the benchmark. Times in microseconds.
struct Record {
  std::string case_name;  ///< e.g. "quadruped_sway"
  long contacts = 0;
  std::string solver;  ///< "stance", "lemke_dense", "lemke_phase2", "ipopt", "ode_dantzig"
  std::string phase;   ///< "phase1", "phase2", "total"
  Summary time_us;
  long failures = 0;
  /// Lemke: pivots; references: solver iterations (Ipopt) or dSolveLCP calls.
  Summary work;
  /// Extra fields (ratio_vs_stance, objective agreement, allocations, ...).
  nlohmann::json extra = nlohmann::json::object();
};

nlohmann::json ToJson(const Record& r);
/// The human-readable table (one row per record, then notes).
std::string ToTable(const std::vector<Record>& records);

}  // namespace stance::bench

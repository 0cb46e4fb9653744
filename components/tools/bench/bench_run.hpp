// The cases of stance-bench: a tick sequence of contact problems solved by
// Phase I + Phase II (Lemke) on every tick, then by the reference solvers
// (Ipopt, ODE's Dantzig) on evenly spaced sample ticks of the same sequence.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bench_report.hpp"
#include "stance/core/types.hpp"

namespace stance::bench {

struct BenchOptions {
  Index ticks = 10000;                              ///< ticks of the quadruped_sway case
  Index contact_ticks = 1000;                       ///< ticks of each sole_contacts case
  std::vector<int> contacts{4, 8, 16, 32, 40, 64};  ///< n of the sole_contacts cases
  bool quadruped = true;                            ///< run quadruped_sway
  bool sole_contacts = true;                        ///< run sole_contacts
  bool references = true;                           ///< run Ipopt and ODE on samples
  Index ipopt_samples = 200;                        ///< cap on Ipopt samples per case
  Index ode_samples = 1000;                         ///< cap on ODE samples per case
  double reference_budget = 1.0;     ///< wall-time cap per case and reference solver [s]
  double lemke_budget = 5.0;         ///< wall-time cap of one case's Lemke loop [s]
  bool warm_start = true;            ///< Phase I/II warm start tick to tick
  bool limit_normal_impulse = true;  ///< Phase I's optional row 1ᵀc_N ≤ κ (paper)
  std::uint64_t seed = 0;            ///< 0: the sway starts at t = 0; else a seeded start time
  double check_tolerance = 1e-6;     ///< relative tolerance of the independent checks
  /// Runs of each case's Lemke loop; every tick's time is its fastest over
  /// the runs (checks, pivots and samples come from the first).
  int runs = 1;
};

/// One case: a sway sequence with points_per_foot contacts per foot.
struct CaseSpec {
  std::string name;
  int points_per_foot = 1;
  Index ticks = 0;
};

/// One tick of a case's stance loop (series "stance"; times the fastest
/// over --runs) or one repeat of its same_tick record (series "same_tick").
struct TickSample {
  const char* series = "";
  std::string case_name;
  long contacts = 0;
  long tick = 0;                          ///< tick of the sequence, or repeat
  double phase1_us = 0, phase2_us = 0;    ///< [µs]
  int phase1_pivots = 0, phase2_iterations = 0;
};

/// What a case printed besides its records (first failures, notes) and,
/// when keep_ticks is set, its per-tick samples.
struct CaseLog {
  std::vector<std::string> notes;
  bool keep_ticks = false;
  std::vector<TickSample> ticks;
};

/// Runs one case and appends its records (stance, ipopt, ode_dantzig × phase1,
/// phase2, total) to `records`.
void RunCase(const CaseSpec& spec, const BenchOptions& options, std::vector<Record>& records,
             CaseLog& log);

/// Adds growth_exponent_median and growth_exponent_max (least-squares slope
/// of log time against log n over the sole_contacts cases) to the Lemke
/// records of those cases, per phase; returns a one-line summary.
std::string AddGrowthExponents(std::vector<Record>& records);

/// Start-time offset of the sequences for a seed [s] (0 for seed 0).
double StartTime(std::uint64_t seed);

}  // namespace stance::bench

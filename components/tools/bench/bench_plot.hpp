// stance-bench's per-tick output: a CSV of every tick's times and work, and
// a gnuplot script that draws it, so that a run's tails can be looked at:
// which slow ticks did more pivots or iterations (the solver), and which did
// the usual work and were slow anyway (the host, like same_tick's repeats).
#pragma once

#include <string>
#include <vector>

#include "bench_run.hpp"

namespace stance::bench {

/// Writes `ticks` as CSV (header: series, case, contacts, tick, phase1_us,
/// phase2_us, total_us, phase1_pivots, phase2_iterations). Returns an empty
/// string, or what went wrong (naming the file).
std::string WriteTicksCsv(const std::string& path, const std::vector<TickSample>& ticks);

/// Writes a gnuplot script to `script` that plots `csv` (as written above)
/// into the PNG `png`: one row per case (in the order of `ticks`), time per
/// tick (log scale; stance and same_tick) on the left, Phase I pivots and
/// Phase II iterations per tick on the right. Then runs gnuplot on it and
/// checks that the PNG is there. Returns an empty string, or what went wrong.
std::string PlotTicks(const std::string& csv, const std::string& script, const std::string& png,
                      const std::vector<TickSample>& ticks);

}  // namespace stance::bench

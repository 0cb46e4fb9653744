#include "bench_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stance::bench {

Summary Summarize(std::vector<double> v) {
  Summary s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.min = v.front();
  s.max = v.back();
  s.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  const auto rank = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(n)));
  s.p99 = v[std::max<std::size_t>(rank, 1) - 1];
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(n);
  return s;
}

nlohmann::json ToJson(const Record& r) {
  nlohmann::json j;
  j["case"] = r.case_name;
  j["contacts"] = r.contacts;
  j["solver"] = r.solver;
  j["phase"] = r.phase;
  j["count"] = r.time_us.count;
  j["min_us"] = r.time_us.min;
  j["median_us"] = r.time_us.median;
  j["p99_us"] = r.time_us.p99;
  j["max_us"] = r.time_us.max;
  j["mean_us"] = r.time_us.mean;
  j["failures"] = r.failures;
  // Lemke counts pivots; stance's Phase II (Newton) and the references count
  // iterations; stance's total is Phase I pivots + Phase II iterations.
  const bool pivots = r.solver.rfind("lemke", 0) == 0 || (r.solver == "stance" && r.phase == "phase1");
  const char* work = pivots ? "pivots" : (r.solver == "stance" && r.phase == "total" ? "steps" : "iterations");
  if (r.work.count > 0) {
    j[std::string(work) + "_min"] = r.work.min;
    j[std::string(work) + "_median"] = r.work.median;
    j[std::string(work) + "_p99"] = r.work.p99;
    j[std::string(work) + "_max"] = r.work.max;
  }
  for (auto it = r.extra.begin(); it != r.extra.end(); ++it) j[it.key()] = it.value();
  return j;
}

namespace {
std::string Number(const nlohmann::json& extra, const char* key, const char* format) {
  if (!extra.contains(key) || !extra[key].is_number()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, extra[key].get<double>());
  return buf;
}
}  // namespace

std::string ToTable(const std::vector<Record>& records) {
  std::string out;
  char line[320];
  std::snprintf(line, sizeof line,
                "%-15s %4s %-11s %-6s %6s %9s %9s %9s %9s %11s %5s %8s %9s %6s\n", "case", "n",
                "solver", "phase", "count", "min_us", "median_us", "p99_us", "max_us",
                "piv/it med|max", "fail", "x_stance", "obj_rel", "allocs");
  out += line;
  std::string previous;
  for (const Record& r : records) {
    const std::string group = r.case_name + std::to_string(r.contacts);
    if (!previous.empty() && group != previous) out += "\n";
    previous = group;
    char work[32] = "-";
    if (r.work.count > 0) std::snprintf(work, sizeof work, "%.0f|%.0f", r.work.median, r.work.max);
    std::snprintf(line, sizeof line,
                  "%-15s %4ld %-11s %-6s %6zu %9.1f %9.1f %9.1f %9.1f %11s %5ld %8s %9s %6s\n",
                  r.case_name.c_str(), r.contacts, r.solver.c_str(), r.phase.c_str(),
                  r.time_us.count, r.time_us.min, r.time_us.median, r.time_us.p99, r.time_us.max,
                  work, r.failures, Number(r.extra, "ratio_vs_stance", "%.1f").c_str(),
                  Number(r.extra, "objective_rel_diff_max", "%.1e").c_str(),
                  Number(r.extra, "allocations_total", "%.0f").c_str());
    out += line;
  }
  out +=
      "\nx_stance: median time / stance's median time for the same case and phase.\n"
      "obj_rel: largest |f_ref - f_stance| / scale over the sampled ticks (scale: see --help).\n"
      "allocs: heap allocations inside stance's solver calls, summed over all ticks.\n"
      "same_tick: a tick of median work solved again and again, identical work every time:\n"
      "  its spread above its min is the host's (preemption, interrupts), not the solver's.\n";
  return out;
}

}  // namespace stance::bench

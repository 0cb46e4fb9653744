// stance-bench: timing and correctness of the two-phase contact solve.
//
// Cases (synthetic problems from stance_synthetic, no simulator):
//   quadruped_sway  the 12-joint quadruped standing on 4 point feet while its
//                   base sways, --ticks consecutive 1 ms ticks (default 10000);
//   sole_contacts   the same robot with disc soles, n = 4k contact points
//                   (--contacts, default 4,8,16,32,40,64), --contact-ticks each.
// Every tick (solver "stance", the controller's defaults): Phase I by Lemke on
// the factored LCP (warm-started from the previous tick), then Phase II by
// Newton on its dual (phase2.hpp), timed around each call, heap allocations
// counted inside the calls, every answer checked independently
// (bench_check.hpp). Then the host's share (solver "same_tick"): one tick
// of median work solved as many times as the case has ticks, identical work
// every time. Then, over the same ticks, two peers side by side:
// Phase I on the design note's dense LCP (solver "lemke_dense") and Phase II
// by Lemke on the design note's LCP (solver "lemke_phase2"), with their time
// ratios and agreement. Then, in the same run, Ipopt and ODE's Dantzig solve
// the same Phase I and Phase II QPs (qp_form.hpp) at evenly spaced sample
// ticks; their objectives are compared with ours on the same QP.
//
// Output: a table, or with --json a JSON list of records with case, contacts,
// solver, phase, count, min_us, median_us, p99_us, max_us, failures, pivots
// (Lemke; Newton iterations for stance's phase2) or iterations (references),
// ratio_vs_stance, objective agreement and allocation counts. Notes (first
// failures) go to stderr.
//
// Exit code: 0 when every answer of stance, same_tick and both Lemke peers passed its checks and no reference
// found a lower objective (by > 1e-5 of its scale), 1 otherwise,
// 2 for bad options, 3 when a problem could not be generated or formed, or
// when --json-file / --ticks-csv / --plot could not be written.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

#include "stance/core/cli_checks.hpp"

#include "bench_plot.hpp"
#include "bench_run.hpp"

namespace {

constexpr const char* kNotes = R"(
Objective agreement: obj_rel = |f_ref - f_stance| / scale on the same QP, with
scale = |½zᵀHz| + |cᵀz| at our z for Phase I, and our full Phase II
objective (½‖x‖² + ½ε‖β‖², generator form) for Phase II. stance_excess_max > 0
means the reference found a lower objective than ours (by that fraction of
the scale). Times: our phases are timed around Phase1Solver::Solve /
Phase2Solver::Solve (assembly included). Reference times include each
solver's own setup (Ipopt's TNLP, ODE's dual) but not BuildPhase1Qp /
BuildPhase2EdgeQp. A reference answer is a failure when its solver does not
report success or it violates the QP's constraints by more than 1e-6 of the
QP's scale.
Exit code: 0 all answers (stance, same_tick and the Lemke peers) verified and
none beaten by a reference, 1 otherwise, 2 bad options, 3 setup error (also:
--json-file, --ticks-csv or --plot could not be written).)";

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) out.push_back(std::stoi(item));
  }
  return out;
}

/// The command line: the run's options and what to print and write.
struct BenchCommandLine {
  stance::bench::BenchOptions o;
  bool json = false;
  std::string cases = "quadruped,contacts";
  std::string contacts = "4,8,16,32,40,64";
  bool cold = false, no_reference = false, no_limit = false;
  std::string json_file, ticks_csv, plot;
};

/// Parses the command line into `c`; returns -1 to go on, else the exit
/// code (0 for --help, 2 for a bad option).
int ParseCommandLine(int argc, char** argv, BenchCommandLine& c) {
  stance::bench::BenchOptions& o = c.o;
  CLI::App app{
      "stance-bench: Phase I + Phase II (Lemke) timing and checks on synthetic contact "
      "problems, side by side with Phase I's dense LCP form, Ipopt and ODE's Dantzig LCP "
      "solver."};
  app.footer(kNotes);
  app.add_flag("--json", c.json, "Print a JSON list of records instead of a table");
  app.add_option("--json-file", c.json_file, "Also write the JSON list to this file");
  app.add_option("--ticks", o.ticks, "Ticks of the quadruped_sway case")
      ->capture_default_str()
      ->check(stance::cli::Positive());
  app.add_option("--contact-ticks", o.contact_ticks, "Ticks of each sole_contacts case")
      ->capture_default_str()
      ->check(stance::cli::Positive());
  app.add_option("--cases", c.cases, "Comma-separated cases: quadruped, contacts")
      ->capture_default_str();
  app.add_option("--contacts", c.contacts,
                 "Contact counts of the sole_contacts cases (multiples of 4)")
      ->capture_default_str();
  app.add_option("--seed", o.seed,
                 "0: the sway starts at t = 0; otherwise a seeded start time in [0, 4) s")
      ->capture_default_str();
  app.add_option("--ipopt-samples", o.ipopt_samples, "Cap on Ipopt samples per case")
      ->capture_default_str()
      ->check(stance::cli::NonNegative());
  app.add_option("--ode-samples", o.ode_samples, "Cap on ODE Dantzig samples per case")
      ->capture_default_str()
      ->check(stance::cli::NonNegative());
  app.add_option("--reference-budget", o.reference_budget,
                 "Wall-time cap per case and reference solver [s]")
      ->capture_default_str();
  app.add_option("--lemke-budget", o.lemke_budget, "Wall-time cap of one case's Lemke loop [s]")
      ->capture_default_str();
  app.add_option("--check-tolerance", o.check_tolerance,
                 "Relative tolerance of the independent answer checks")
      ->capture_default_str();
  app.add_option("--runs", o.runs,
                 "Runs of each case's Lemke loop; a tick's time is its fastest over the runs "
                 "(removes most host preemption from single ticks)")
      ->check(stance::cli::Positive())
      ->capture_default_str();
  app.add_option("--ticks-csv", c.ticks_csv,
                 "Write every tick's times and work (stance loop and same_tick repeats) to this CSV");
  app.add_option("--plot", c.plot,
                 "Plot them with gnuplot into this PNG (also writes PNG.csv, unless --ticks-csv, "
                 "and the script PNG.gp)");
  app.add_flag("--cold", c.cold, "Disable the tick-to-tick warm start");
  app.add_flag("--no-reference", c.no_reference, "Skip Ipopt and ODE");
  app.add_flag(
      "--no-normal-limit", c.no_limit,
      "Solve Phase I without the optional row 1ᵀc_N ≤ κ (Phase1Parameters::limit_normal_impulse)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // --help: 0; a bad option: 2, as documented above
  }
  return -1;
}

/// The flags, cases and contact counts into c.o; false (with a message on
/// stderr) when --cases or --contacts is not understood.
bool ApplyCommandLine(BenchCommandLine& c) {
  stance::bench::BenchOptions& o = c.o;
  o.warm_start = !c.cold;
  o.references = !c.no_reference;
  o.limit_normal_impulse = !c.no_limit;
  o.quadruped = o.sole_contacts = false;
  {
    std::stringstream in(c.cases);
    std::string item;
    while (std::getline(in, item, ',')) {
      if (item == "quadruped") {
        o.quadruped = true;
      } else if (item == "contacts") {
        o.sole_contacts = true;
      } else if (!item.empty()) {
        std::cerr << "stance-bench: --cases: unknown case '" << item << "' (quadruped, contacts)\n";
        return false;
      }
    }
  }
  try {
    o.contacts = ParseList(c.contacts);
  } catch (const std::exception&) {
    std::cerr << "stance-bench: --contacts: expected a comma-separated list of integers, got '"
              << c.contacts << "'\n";
    return false;
  }
  for (int n : o.contacts) {
    if (n < 4 || n % 4 != 0) {
      std::cerr << "stance-bench: --contacts: " << n
                << " is not a positive multiple of 4 (4 feet)\n";
      return false;
    }
  }
  return true;
}

/// The per-tick CSV, its plot and the JSON file asked for; returns what
/// could not be written ("" when all was).
std::string WriteFiles(BenchCommandLine& c, const stance::bench::CaseLog& log,
                       const nlohmann::json& list) {
  // Per-tick output (a failure here is a setup error: exit 3 after the rest is printed).
  std::string output_error;
  if (!c.ticks_csv.empty()) {
    output_error = stance::bench::WriteTicksCsv(c.ticks_csv, log.ticks);
    if (output_error.empty()) {
      std::cerr << "stance-bench: wrote " << c.ticks_csv << " (" << log.ticks.size() << " ticks)\n";
    }
  }
  if (!c.plot.empty() && output_error.empty()) {
    output_error = stance::bench::PlotTicks(c.ticks_csv, c.plot + ".gp", c.plot, log.ticks);
    if (output_error.empty()) std::cerr << "stance-bench: plot: " << c.plot << "\n";
  }
  if (!output_error.empty()) std::cerr << "stance-bench: " << output_error << "\n";
  if (!c.json_file.empty()) {
    std::ofstream file(c.json_file);
    file << list.dump(1) << "\n";
    if (!file) {
      std::cerr << "stance-bench: " << c.json_file << ": cannot write\n";
      if (output_error.empty()) output_error = c.json_file + ": cannot write";
    }
  }
  return output_error;
}

}  // namespace

int main(int argc, char** argv) {
  BenchCommandLine c;
  const int parsed = ParseCommandLine(argc, argv, c);
  if (parsed >= 0) return parsed;
  if (!ApplyCommandLine(c)) return 2;
  const stance::bench::BenchOptions& o = c.o;

  std::vector<stance::bench::CaseSpec> specs;
  if (o.quadruped) specs.push_back({"quadruped_sway", 1, o.ticks});
  if (o.sole_contacts) {
    for (int n : o.contacts) specs.push_back({"sole_contacts", n / 4, o.contact_ticks});
  }
  std::vector<stance::bench::Record> records;
  stance::bench::CaseLog log;
  log.keep_ticks = !c.ticks_csv.empty() || !c.plot.empty();
  if (!c.plot.empty() && c.ticks_csv.empty()) c.ticks_csv = c.plot + ".csv";
  for (const auto& spec : specs) {
    stance::bench::RunCase(spec, o, records, log);
    if (!c.json)
      std::cerr << "stance-bench: done " << spec.name << " n=" << 4 * spec.points_per_foot << "\n";
  }
  for (const std::string& note : log.notes) std::cerr << "note: " << note << "\n";
  const std::string growth = stance::bench::AddGrowthExponents(records);

  long failures = 0, suboptimal = 0;
  for (const auto& r : records) {
    if (r.solver == "stance" && r.phase == "total") failures += r.failures;
    if (r.solver == "lemke_dense" || r.solver == "lemke_phase2" || r.solver == "same_tick")
      failures += r.failures;  // one phase each
    if (r.solver != "stance" && r.phase == "total")
      suboptimal += r.extra.value("stance_suboptimal", 0L);
  }
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : records) list.push_back(stance::bench::ToJson(r));
  const std::string output_error = WriteFiles(c, log, list);
  if (c.json) {
    std::cout << list.dump(1) << "\n";
  } else {
    std::cout << stance::bench::ToTable(records) << growth;
    std::cout << "Failures (failed or unverified answers: stance, same_tick, dense Phase I and Lemke Phase II peers): " << failures << "\n";
    std::cout << "Suboptimal (sampled solves where a feasible reference found an objective "
                 "lower by > 1e-5 of its scale): "
              << suboptimal << "\n";
  }
  if (failures != 0 || suboptimal != 0) return 1;  // a wrong answer outranks a lost file
  return output_error.empty() ? 0 : 3;
}

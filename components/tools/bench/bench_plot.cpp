#include "bench_plot.hpp"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sys/stat.h>
#include <sys/wait.h>
#include <utility>

namespace stance::bench {
namespace {

/// The (case, contacts) pairs of `ticks`, in their first order.
std::vector<std::pair<std::string, long>> Cases(const std::vector<TickSample>& ticks) {
  std::vector<std::pair<std::string, long>> cases;
  for (const TickSample& t : ticks) {
    const std::pair<std::string, long> c{t.case_name, t.contacts};
    bool seen = false;
    for (const auto& known : cases) seen = seen || known == c;
    if (!seen) cases.push_back(c);
  }
  return cases;
}

/// `text` single-quoted, with its own single quotes written as `quote`
/// (gnuplot doubles them; the shell ends the string, adds one, restarts).
std::string SingleQuoted(const std::string& text, const char* quote) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string(quote) : std::string(1, c);
  return out + "'";
}
std::string Quoted(const std::string& text) { return SingleQuoted(text, "''"); }  // for gnuplot
std::string ShellQuoted(const std::string& text) { return SingleQuoted(text, "'\\''"); }

}  // namespace

std::string WriteTicksCsv(const std::string& path, const std::vector<TickSample>& ticks) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return path + ": cannot open for writing";
  std::fprintf(f, "series,case,contacts,tick,phase1_us,phase2_us,total_us,phase1_pivots,phase2_iterations\n");
  for (const TickSample& t : ticks) {
    std::fprintf(f, "%s,%s,%ld,%ld,%.3f,%.3f,%.3f,%d,%d\n", t.series, t.case_name.c_str(), t.contacts,
                 t.tick, t.phase1_us, t.phase2_us, t.phase1_us + t.phase2_us, t.phase1_pivots,
                 t.phase2_iterations);
  }
  const bool ok = std::fclose(f) == 0;
  return ok ? std::string() : path + ": write failed";
}

std::string PlotTicks(const std::string& csv, const std::string& script, const std::string& png,
                      const std::vector<TickSample>& ticks) {
  const auto cases = Cases(ticks);
  if (cases.empty()) return "no ticks to plot";
  std::ofstream gp(script);
  if (!gp) return script + ": cannot open for writing";
  const int height = 60 + 280 * static_cast<int>(cases.size());
  gp << "# stance-bench --plot: time and work per tick; gnuplot " << ShellQuoted(script) << "\n"
     << "if (strstrt(GPVAL_TERMINALS, \"pngcairo\") > 0) {\n"
     << "  set terminal pngcairo noenhanced size 1400," << height << " font \"Sans,9\"\n"
     << "} else {\n"
     << "  set terminal png size 1400," << height << "\n"
     << "}\n"
     << "set output " << Quoted(png) << "\n"
     << "set datafile separator \",\"\n"
     << "set datafile columnheaders\n"
     << "set key top right\n"
     << "set grid\n"
     << "set multiplot layout " << cases.size() << ",2 title \"stance-bench: time and work per tick"
     << " (same_tick: one tick of median work repeated; its spread is the host's)\"\n";
  const std::string data = Quoted(csv);
  for (const auto& [name, contacts] : cases) {
    const std::string is_case =
        "strcol(2) eq \"" + name + "\" && $3 == " + std::to_string(contacts);
    // x and y both NaN off the series, so that autoscale sees only its rows.
    auto columns = [&](const char* series, int y) {
      const std::string when = "(strcol(1) eq \"" + std::string(series) + "\" && " + is_case + ")";
      return "using (" + when + " ? $4 : NaN):(" + when + " ? $" + std::to_string(y) + " : NaN)";
    };
    gp << "set title \"" << name << ", " << contacts
       << " contacts: Phase I + Phase II per tick [us]\"\n"
       << "set logscale y\n"
       << "set xlabel \"tick (same_tick: repeat)\"\n"
       << "plot " << data << " " << columns("stance", 7)
       << " with points pt 7 ps 0.3 lc rgb \"#1f77b4\" title \"stance\", \\\n"
       << "     " << data << " " << columns("same_tick", 7)
       << " with points pt 7 ps 0.3 lc rgb \"#ff7f0e\" title \"same_tick\"\n"
       << "unset logscale y\n"
       << "set title \"" << name << ", " << contacts << " contacts: work per tick (stance)\"\n"
       << "set xlabel \"tick\"\n"
       << "plot " << data << " " << columns("stance", 8)
       << " with impulses lc rgb \"#2ca02c\" title \"Phase I pivots\", \\\n"
       << "     " << data << " " << columns("stance", 9)
       << " with points pt 7 ps 0.4 lc rgb \"#d62728\" title \"Phase II iterations\"\n";
  }
  gp << "unset multiplot\n";
  gp.close();
  if (!gp) return script + ": write failed";
  std::remove(png.c_str());
  // gnuplot's own messages go to stderr: stdout may be the JSON list.
  const std::string command = "gnuplot " + ShellQuoted(script) + " 1>&2";
  const int status = std::system(command.c_str());
  if (status == -1 || !WIFEXITED(status)) return "could not run gnuplot";
  if (WEXITSTATUS(status) == 127) return "gnuplot not found (Debian: apt-get install gnuplot-nox)";
  if (WEXITSTATUS(status) != 0) return "gnuplot " + script + " failed (exit " + std::to_string(WEXITSTATUS(status)) + ")";
  struct stat info {};
  if (stat(png.c_str(), &info) != 0 || info.st_size == 0) return png + ": gnuplot wrote no image";
  return std::string();
}

}  // namespace stance::bench

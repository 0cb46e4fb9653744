#include "bench_run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "stance/core/allocation_counter.hpp"
#include "bench_check.hpp"
#include "stance/contact/phase2.hpp"
#include "stance/contact/qp_form.hpp"
#include "stance/core/clock.hpp"
#include "stance/reference/dantzig_qp.hpp"
#include "stance/reference/ipopt_qp.hpp"
#include "stance/synthetic/generators.hpp"

namespace stance::bench {
namespace {

using contact::ContactProblem;
constexpr std::size_t kMaxNotes = 5;
/// Untimed solves before same_tick's repeats (its warm starts settle by then).
constexpr int kSameTickWarmups = 8;
/// A sample where a (feasible) reference beats Lemke's objective by more than
/// this fraction of the objective's scale counts as a suboptimal Lemke answer.
/// (ODE's regularized answers differ from the optimum by up to ~1e-6.)
constexpr double kSuboptimal = 1e-5;

/// Lemke's answers at a sample tick, for the side-by-side comparison.
struct StoredSample {
  Index tick = 0;
  VectorX z1, x1, z2;
  double kappa = -1.0;  // κ of Lemke's Phase I, -1 when the row was not used
  VectorX beta2;  // Phase II's edge weights (Phase2Method::kNewton)
  bool phase2_ok = false;
  double phase2_objective = 0.0;  // Phase II's own objective (phase2.hpp)
};

struct LemkeRun {
  std::vector<double> t1, t2, tt, p1, p2, pt;  // µs and pivots per tick
  std::vector<double> objective1;              // Phase I objective per tick (NaN when failed)
  std::vector<double> torque_norm2;            // Phase II ‖x‖ per tick (NaN when not solved)
  long fail1 = 0, fail2 = 0, fail_total = 0, fallbacks = 0, warm1 = 0, warm2 = 0;
  std::size_t alloc1 = 0, alloc2 = 0, new_calls = 0, alloc_max = 0, alloc_ticks = 0;
  bool truncated = false;
  long nondeterministic = 0;  // ticks whose pivots differed between runs
  std::vector<StoredSample> samples;
};

synthetic::StandingSequence MakeSequence(const CaseSpec& spec) {
  synthetic::SwayParameters sway;
  sway.ticks = spec.ticks;
  sway.layout.points_per_foot = spec.points_per_foot;
  return synthetic::StandingSequence(sway);
}

Index FirstTick(const synthetic::StandingSequence& seq, const BenchOptions& o) {
  return static_cast<Index>(std::llround(StartTime(o.seed) / seq.sway().h));
}

contact::Phase1Parameters Phase1Params(const BenchOptions& o) {
  contact::Phase1Parameters p;
  p.warm_start = o.warm_start;
  p.limit_normal_impulse = o.limit_normal_impulse;
  return p;
}
contact::Phase2Parameters Phase2Params(const BenchOptions& o) {
  contact::Phase2Parameters p;
  p.warm_start = o.warm_start;
  return p;
}

void Note(CaseLog& log, const std::string& text) {
  if (log.notes.size() < 4 * kMaxNotes) log.notes.push_back(text);
}

/// One control loop over the sequence: its own workspaces, results sized
/// once as a control loop would.
struct LemkeLoop {
  contact::Phase1Workspace ws1;
  contact::Phase2Workspace ws2;
  contact::Phase1Result r1;
  contact::Phase2Result r2;
  LemkeLoop(Index nv, Index nq, Index n) : ws1(nv, n), ws2(nv, n) {
    r1.z.setZero(5 * n);
    r1.x.setZero(nq);
    r2.z.setZero(5 * n);
    r2.x.setZero(nq);
    r2.beta.setZero(4 * n);
  }
};

struct TickCost {
  double s1 = 0, s2 = 0;  // [s]
};

/// Solves one tick, counts its allocations into `run`, returns its times.
TickCost SolveTick(const ContactProblem& problem, const contact::Phase1Parameters& params1,
                   const contact::Phase2Parameters& params2, LemkeLoop& loop, LemkeRun& run) {
  TickCost c;
  const CountAllocations scope;
  const Stopwatch w1;
  contact::Phase1Solver::Solve(problem, params1, loop.ws1, loop.r1);
  c.s1 = w1.Seconds();
  const std::size_t a1 = scope.count();
  const Stopwatch w2;
  contact::Phase2Solver::Solve(problem, loop.r1, params2, loop.ws2, loop.r2);
  c.s2 = w2.Seconds();
  const std::size_t a2 = scope.count() - a1;
  run.new_calls += scope.operator_new_calls();
  run.alloc1 += a1;
  run.alloc2 += a2;
  run.alloc_max = std::max(run.alloc_max, a1 + a2);
  if (a1 + a2 > 0) ++run.alloc_ticks;
  return c;
}

/// Tick k's times, work and checks into `run` (its answers kept when k is
/// a sample tick, every `stride`); `notes`: the case's notes so far.
void RecordTick(const CaseSpec& spec, Index n, Index k, Index stride, const ContactProblem& problem,
                const LemkeLoop& loop, const TickCost& c, const contact::Phase1Parameters& params1,
                const BenchOptions& o, CaseLog& log, std::size_t& notes, LemkeRun& run) {
  const contact::Phase1Result& r1 = loop.r1;
  const contact::Phase2Result& r2 = loop.r2;
  run.t1.push_back(1e6 * c.s1);
  run.t2.push_back(1e6 * c.s2);
  run.tt.push_back(1e6 * (c.s1 + c.s2));
  run.p1.push_back(r1.lcp.pivots);
  run.objective1.push_back(r1.status == contact::PhaseStatus::kSolved ? r1.objective : NAN);
  run.torque_norm2.push_back(r2.status == contact::PhaseStatus::kSolved ? r2.torque_norm : NAN);
  run.p2.push_back(r2.lcp.pivots);
  run.pt.push_back(r1.lcp.pivots + r2.lcp.pivots);
  if (r1.lcp.warm_start == lcp::WarmStart::kAccepted) ++run.warm1;
  if (r2.lcp.warm_start == lcp::WarmStart::kAccepted) ++run.warm2;
  if (r2.status == contact::PhaseStatus::kFallback) ++run.fallbacks;

  const std::string e1 = CheckPhase1(problem, r1, o.check_tolerance);
  const std::string e2 = e1.empty() ? CheckPhase2(problem, r1, r2, o.check_tolerance)
                                    : std::string("phase2: not run on a failed phase1");
  run.fail1 += !e1.empty();
  run.fail2 += !e2.empty();
  run.fail_total += !(e1.empty() && e2.empty());
  if (!(e1.empty() && e2.empty()) && notes++ < kMaxNotes) {
    Note(log,
         spec.name + " n=" + std::to_string(n) + " tick " + std::to_string(k) + ": " + e1 + e2);
  }
  if (k % stride == 0 && e1.empty()) {
    StoredSample s;
    s.tick = k;
    s.kappa = params1.limit_normal_impulse ? r1.kappa : -1.0;
    s.z1 = r1.z;
    s.x1 = r1.x;
    s.z2 = r2.z;
    s.beta2 = r2.beta;
    s.phase2_ok = e2.empty();
    s.phase2_objective = r2.objective;
    run.samples.push_back(std::move(s));
  }
}

/// Further runs of the same loop over `run`'s ticks (the solves are
/// deterministic: the same ticks, pivots and iterations) keep each tick's
/// fastest time, which removes most of what host preemption adds to single
/// ticks. `problem`: the first run's, filled again for each tick.
void KeepFastestTimes(const CaseSpec& spec, const synthetic::StandingSequence& seq, Index k0,
                      const contact::Phase1Parameters& params1,
                      const contact::Phase2Parameters& params2, const BenchOptions& o,
                      ContactProblem& problem, CaseLog& log, LemkeRun& run) {
  const Index n = seq.contacts(), nv = seq.robot().nv(), nq = seq.robot().nq();
  const std::size_t ticks = run.t1.size();
  for (int extra = 1; extra < o.runs; ++extra) {
    LemkeLoop loop(nv, nq, n);
    for (std::size_t k = 0; k < ticks; ++k) {
      seq.Fill(k0 + static_cast<Index>(k), problem);
      const TickCost c = SolveTick(problem, params1, params2, loop, run);
      run.t1[k] = std::min(run.t1[k], 1e6 * c.s1);
      run.t2[k] = std::min(run.t2[k], 1e6 * c.s2);
      run.tt[k] = std::min(run.tt[k], 1e6 * (c.s1 + c.s2));
      if (loop.r1.lcp.pivots != run.p1[k] || loop.r2.lcp.pivots != run.p2[k]) {
        if (run.nondeterministic++ == 0) {
          Note(log, spec.name + " n=" + std::to_string(n) + " tick " + std::to_string(k) +
                        ": pivots differ between runs");
        }
      }
    }
  }
}

LemkeRun RunLemke(const CaseSpec& spec, const synthetic::StandingSequence& seq,
                  const BenchOptions& o, CaseLog& log) {
  const Index n = seq.contacts(), nv = seq.robot().nv(), nq = seq.robot().nq();
  const Index k0 = FirstTick(seq, o);
  const contact::Phase1Parameters params1 = Phase1Params(o);
  const contact::Phase2Parameters params2 = Phase2Params(o);
  LemkeRun run;
  LemkeLoop first(nv, nq, n);
  ContactProblem problem;
  const Index stride =
      std::max<Index>(1, spec.ticks / std::max<Index>(1, std::max(o.ipopt_samples, o.ode_samples)));

  for (auto* v : {&run.t1, &run.t2, &run.tt, &run.p1, &run.p2, &run.pt, &run.objective1,
                  &run.torque_norm2}) {
    v->reserve(static_cast<std::size_t>(spec.ticks));
  }
  std::size_t notes = 0;
  const Stopwatch budget;
  for (Index k = 0; k < spec.ticks; ++k) {
    seq.Fill(k0 + k, problem);
    const TickCost c = SolveTick(problem, params1, params2, first, run);
    RecordTick(spec, n, k, stride, problem, first, c, params1, o, log, notes, run);
    if (budget.Seconds() > o.lemke_budget) {
      run.truncated = k + 1 < spec.ticks;
      break;
    }
  }
  KeepFastestTimes(spec, seq, k0, params1, params2, o, problem, log, run);
  return run;
}

void AddLemkeRecords(const CaseSpec& spec, Index n, const LemkeRun& run, const BenchOptions& o,
                     std::vector<Record>& records) {
  struct Row {
    const char* phase;
    const std::vector<double>& t;
    const std::vector<double>& p;
    long failures;
  };
  for (const Row& row :
       {Row{"phase1", run.t1, run.p1, run.fail1}, Row{"phase2", run.t2, run.p2, run.fail2},
        Row{"total", run.tt, run.pt, run.fail_total}}) {
    Record r;
    r.case_name = spec.name;
    r.contacts = static_cast<long>(n);
    r.solver = "stance";
    r.phase = row.phase;
    r.time_us = Summarize(row.t);
    r.work = Summarize(row.p);
    r.failures = row.failures;
    r.extra["warm_start"] = o.warm_start;
    r.extra["phase1_method"] = "lemke_factored";
    r.extra["phase2_method"] = contact::ToString(Phase2Params(o).method);
    r.extra["normal_impulse_limit"] = o.limit_normal_impulse;
    r.extra["check_tolerance"] = o.check_tolerance;
    if (run.truncated) r.extra["truncated_by_budget"] = true;
    r.extra["runs"] = o.runs;
    if (o.runs > 1) r.extra["ticks_with_different_pivots"] = run.nondeterministic;
    // The first tick is a cold start (no warm basis; in the first case of a
    // run also the process's first solve: cold code, first-touch memory).
    if (!row.t.empty()) {
      r.extra["first_tick_us"] = row.t.front();
      r.extra["max_after_first_tick_us"] =
          row.t.size() > 1 ? *std::max_element(row.t.begin() + 1, row.t.end()) : 0.0;
    }
    const std::string p(row.phase);
    if (p == "phase1") {
      r.extra["allocations_total"] = run.alloc1;
      r.extra["warm_start_accepted"] = run.warm1;
    } else if (p == "phase2") {
      r.extra["allocations_total"] = run.alloc2;
      r.extra["warm_start_accepted"] = run.warm2;
      r.extra["fallbacks"] = run.fallbacks;
    } else {
      r.extra["allocations_total"] = run.alloc1 + run.alloc2;
      r.extra["allocations_max_per_tick"] = run.alloc_max;
      r.extra["ticks_with_allocations"] = run.alloc_ticks;
      r.extra["operator_new_calls"] = run.new_calls;
    }
    records.push_back(std::move(r));
  }
}

/// The record of a peer solver timed over the same ticks as the stance run:
/// times `t` and work `piv` per tick, and its median time against stance's
/// own times `ours` for the same phase.
Record PeerRecord(const CaseSpec& spec, Index n, const char* solver, const char* phase,
                  const std::vector<double>& t, const std::vector<double>& piv, long failures,
                  const std::vector<double>& ours, const BenchOptions& o) {
  Record rec;
  rec.case_name = spec.name;
  rec.contacts = static_cast<long>(n);
  rec.solver = solver;
  rec.phase = phase;
  rec.time_us = Summarize(t);
  rec.work = Summarize(piv);
  rec.failures = failures;
  const Summary stance = Summarize(ours);
  if (stance.median > 0 && rec.time_us.count > 0) rec.extra["ratio_vs_stance"] = rec.time_us.median / stance.median;
  rec.extra["warm_start"] = o.warm_start;
  return rec;
}

/// The host's share of the spread, measured next to the stance run: one
/// tick of the case (the first with the stance run's median work) solved
/// again and again as many times as the case has ticks, warm from
/// itself. Every repeat does identical work (the same pivots and iterations,
/// which it checks), so whatever its times spread above their minimum is the
/// machine's — preemption, interrupts, cache and frequency changes — not the
/// solver's: a case's maximum says something about the solver only where it
/// stands above this record's.
void RunSameTick(const CaseSpec& spec, const synthetic::StandingSequence& seq,
                 const LemkeRun& stance, const BenchOptions& o, std::vector<Record>& records,
                 CaseLog& log) {
  const std::size_t ticks = stance.tt.size();
  if (ticks == 0) return;
  // The first tick with the median work (pivots + iterations), so that the
  // choice does not depend on the run's timing.
  std::vector<double> work = stance.pt;
  std::nth_element(work.begin(), work.begin() + static_cast<std::ptrdiff_t>(ticks / 2), work.end());
  const double median_work = work[ticks / 2];
  std::size_t tick = 0;
  while (tick + 1 < ticks && stance.pt[tick] != median_work) ++tick;
  const Index n = seq.contacts(), nv = seq.robot().nv();
  contact::Phase1Workspace ws1(nv, n);
  contact::Phase2Workspace ws2(nv, n);
  const contact::Phase1Parameters params1 = Phase1Params(o);
  const contact::Phase2Parameters params2 = Phase2Params(o);
  contact::Phase1Result r1;
  contact::Phase2Result r2;
  ContactProblem problem;
  seq.Fill(FirstTick(seq, o) + static_cast<Index>(tick), problem);
  // Untimed: the first solve is cold and sizes the results; the warm starts
  // from itself then settle within a few solves (Phase I's cold and warm
  // answers can differ inside its optimal set, and so can Phase II's last
  // dual point), and every later repeat must do the work of the last of these.
  int pivots1 = -1, pivots2 = -1;
  for (int warmup = 0; warmup < kSameTickWarmups; ++warmup) {
    contact::Phase1Solver::Solve(problem, params1, ws1, r1);
    contact::Phase2Solver::Solve(problem, r1, params2, ws2, r2);
    pivots1 = r1.lcp.pivots, pivots2 = r2.lcp.pivots;
  }
  std::vector<double> t, piv;
  t.reserve(ticks);
  piv.reserve(ticks);
  long different = 0;
  if (log.keep_ticks) log.ticks.reserve(log.ticks.size() + ticks);  // no growth between repeats
  for (std::size_t k = 0; k < ticks; ++k) {
    // Timed as the stance loop is: one stopwatch per phase.
    const Stopwatch w1;
    contact::Phase1Solver::Solve(problem, params1, ws1, r1);
    const double s1 = w1.Seconds();
    const Stopwatch w2;
    contact::Phase2Solver::Solve(problem, r1, params2, ws2, r2);
    const double s2 = w2.Seconds();
    t.push_back(1e6 * (s1 + s2));
    piv.push_back(r1.lcp.pivots + r2.lcp.pivots);
    different += r1.lcp.pivots != pivots1 || r2.lcp.pivots != pivots2;
    if (log.keep_ticks) {
      log.ticks.push_back({"same_tick", spec.name, static_cast<long>(n), static_cast<long>(k), 1e6 * s1,
                           1e6 * s2, r1.lcp.pivots, r2.lcp.pivots});
    }
  }
  const std::string e1 = CheckPhase1(problem, r1, o.check_tolerance);
  const std::string e2 = e1.empty() ? CheckPhase2(problem, r1, r2, o.check_tolerance) : e1;
  const long failures = e2.empty() && different == 0 ? 0 : 1;
  if (failures != 0) {
    Note(log, "same_tick " + spec.name + " n=" + std::to_string(n) + " tick " + std::to_string(tick) + ": " +
                  (e2.empty() ? std::to_string(different) + " repeats did other work than the last warm-up" : e2));
  }
  Record rec = PeerRecord(spec, n, "same_tick", "total", t, piv, failures, stance.tt, o);
  rec.extra["tick"] = tick;
  rec.extra["repeats_with_different_pivots"] = different;
  records.push_back(std::move(rec));
}

/// Phase I on the design note's dense LCP (Phase1LcpForm::kDense), warm-started
/// over the same ticks right after the factored run: the peer that shows
/// what the factored form buys, with its objective checked against it.
void RunDensePhase1(const CaseSpec& spec, const synthetic::StandingSequence& seq,
                    const LemkeRun& lemke, const BenchOptions& o, std::vector<Record>& records,
                    CaseLog& log) {
  const Index n = seq.contacts(), nv = seq.robot().nv();
  const Index k0 = FirstTick(seq, o);
  contact::Phase1Workspace ws(nv, n);
  contact::Phase1Parameters params = Phase1Params(o);
  params.lcp_form = contact::Phase1LcpForm::kDense;
  contact::Phase1Result r;
  ContactProblem problem;
  std::vector<double> t, piv, rel;
  long failures = 0;
  std::size_t notes = 0;
  const Stopwatch budget;
  for (std::size_t k = 0; k < lemke.t1.size(); ++k) {
    seq.Fill(k0 + static_cast<Index>(k), problem);
    const Stopwatch w;
    contact::Phase1Solver::Solve(problem, params, ws, r);
    t.push_back(1e6 * w.Seconds());
    piv.push_back(r.lcp.pivots);
    const std::string e = CheckPhase1(problem, r, o.check_tolerance);
    failures += !e.empty();
    if (!e.empty() && notes++ < kMaxNotes) {
      Note(log, "lemke_dense " + spec.name + " n=" + std::to_string(n) + " tick " + std::to_string(k) + ": " + e);
    }
    if (e.empty() && std::isfinite(lemke.objective1[k])) {
      rel.push_back(std::abs(r.objective - lemke.objective1[k]) / (std::abs(r.objective) + 1e-300));
    }
    if (budget.Seconds() > o.lemke_budget) break;
  }
  Record rec = PeerRecord(spec, n, "lemke_dense", "phase1", t, piv, failures, lemke.t1, o);
  if (!rel.empty()) rec.extra["objective_rel_diff_max"] = *std::max_element(rel.begin(), rel.end());
  records.push_back(std::move(rec));
}

/// Phase II by Lemke on the design note's LCP (Phase2Method::kLemke), from
/// the same Phase I answers (Phase I re-run, untimed, over the same ticks:
/// deterministic, so the same answers), warm-started tick to tick: the peer
/// of the default Newton method, with the time ratio and the agreement of
/// the torque norms with those of the stance run.
void RunLemkePhase2(const CaseSpec& spec, const synthetic::StandingSequence& seq,
                    const LemkeRun& stance, const BenchOptions& o, std::vector<Record>& records,
                    CaseLog& log) {
  const Index n = seq.contacts(), nv = seq.robot().nv();
  const Index k0 = FirstTick(seq, o);
  contact::Phase1Workspace ws1(nv, n);
  contact::Phase2Workspace ws2(nv, n);
  const contact::Phase1Parameters params1 = Phase1Params(o);
  contact::Phase2Parameters params2 = Phase2Params(o);
  params2.method = contact::Phase2Method::kLemke;
  contact::Phase1Result r1;
  contact::Phase2Result r2;
  ContactProblem problem;
  std::vector<double> t, piv, gap;
  long failures = 0, fallbacks = 0;
  std::size_t notes = 0;
  const Stopwatch budget;
  for (std::size_t k = 0; k < stance.t2.size(); ++k) {
    seq.Fill(k0 + static_cast<Index>(k), problem);
    contact::Phase1Solver::Solve(problem, params1, ws1, r1);
    if (r1.status != contact::PhaseStatus::kSolved) continue;
    const Stopwatch w;
    contact::Phase2Solver::Solve(problem, r1, params2, ws2, r2);
    t.push_back(1e6 * w.Seconds());
    piv.push_back(r2.lcp.pivots);
    fallbacks += r2.status == contact::PhaseStatus::kFallback;
    const std::string e = CheckPhase2(problem, r1, r2, o.check_tolerance);
    failures += !e.empty();
    if (!e.empty() && notes++ < kMaxNotes) {
      Note(log, "lemke_phase2 " + spec.name + " n=" + std::to_string(n) + " tick " +
                    std::to_string(k) + ": " + e);
    }
    if (e.empty() && std::isfinite(stance.torque_norm2[k])) {
      gap.push_back(std::abs(stance.torque_norm2[k] - r2.torque_norm) / (1.0 + r1.x.norm()));
    }
    if (budget.Seconds() > o.lemke_budget) break;
  }
  Record rec = PeerRecord(spec, n, "lemke_phase2", "phase2", t, piv, failures, stance.t2, o);
  if (!gap.empty()) rec.extra["torque_norm_rel_diff_max"] = *std::max_element(gap.begin(), gap.end());
  rec.extra["fallbacks"] = fallbacks;
  records.push_back(std::move(rec));
}

bool Succeeded(const reference::ReferenceResult& r) {
  return r.status == reference::ReferenceStatus::kSolved ||
         r.status == reference::ReferenceStatus::kAcceptable;
}

/// A reference answer counts as correct when its solver reports success and
/// it is feasible to 1e-6 of the QP's scale.
bool Accept(const contact::DenseQp& qp, const reference::ReferenceResult& r) {
  const double scale = std::max({qp.b.size() > 0 ? qp.b.lpNorm<Eigen::Infinity>() : 0.0,
                                 r.x.size() > 0 ? r.x.lpNorm<Eigen::Infinity>() : 0.0, 1e-12});
  return Succeeded(r) && r.max_violation <= 1e-6 * scale;
}

double Max(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end());
}

/// A reference solver's answers at the sample ticks, against Lemke's: times
/// [µs], iterations, objective differences, violations and counts.
struct ReferenceStats {
  std::vector<double> t1, t2, tt, i1, i2, it, rel1, rel2, ex1, ex2, call1, call2, viol, nullres;
  long fail1 = 0, fail2 = 0, failt = 0, worse1 = 0, worse2 = 0;
  std::size_t notes = 0;
};

/// The reference's Phase I on the QP Lemke solved at sample `s` (its answer
/// into `a`); returns whether it is accepted.
template <typename Solver>
bool ComparePhase1(const char* name, Solver& solver, const CaseSpec& spec, Index n,
                   const ContactProblem& problem, const StoredSample& s, CaseLog& log,
                   ReferenceStats& st, reference::ReferenceResult& a) {
  // The same QP Lemke solved: with the row 1ᵀc_N ≤ κ when Phase I used it.
  const contact::DenseQp qp1 = contact::BuildPhase1Qp(problem, s.kappa);
  a = solver.Solve(qp1);
  const bool ok1 = Accept(qp1, a);
  const double f1 = qp1.Objective(s.z1);
  const double scale1 =
      0.5 * std::abs(s.z1.dot(qp1.H * s.z1)) + std::abs(qp1.c.dot(s.z1)) + 1e-300;
  if (ok1) {
    st.rel1.push_back(std::abs(a.objective - f1) / scale1);
    st.ex1.push_back((f1 - a.objective) / scale1);
    if (st.ex1.back() > kSuboptimal) {
      ++st.worse1;
      if (st.notes++ < kMaxNotes) {
        Note(log, std::string(name) + " " + spec.name + " n=" + std::to_string(n) + " tick " +
                      std::to_string(s.tick) +
                      " phase1: Lemke's objective exceeds the reference's by " +
                      std::to_string(st.ex1.back()) + " of its scale");
      }
    }
  }
  st.viol.push_back(a.max_violation);
  st.t1.push_back(1e6 * a.seconds);
  st.call1.push_back(1e6 * a.solver_seconds);
  st.i1.push_back(a.iterations);
  st.fail1 += !ok1;
  if (!ok1 && st.notes++ < kMaxNotes) {
    Note(log, std::string(name) + " " + spec.name + " n=" + std::to_string(n) + " tick " +
                  std::to_string(s.tick) + " phase1: " + reference::ToString(a.status) + " " +
                  a.message + " violation " + std::to_string(a.max_violation));
  }
  return ok1;
}

/// The reference's Phase II on the QP our method solved at sample `s`, and
/// the totals with its Phase I (`a`, accepted when `ok1`).
template <typename Solver>
void ComparePhase2(const char* name, Solver& solver, const CaseSpec& spec, Index n,
                   const ContactProblem& problem, const StoredSample& s,
                   const contact::Phase2Parameters& params2, const reference::ReferenceResult& a,
                   bool ok1, CaseLog& log, ReferenceStats& st) {
  // The same Phase II QP our method solved (generator form for Newton, the
  // design note's w form for Lemke), and the check that z stays in
  // z* + null(R_b) either way.
  MatrixX P;
  const contact::DenseQp qp_w = contact::BuildPhase2Qp(problem, s.z1, s.x1, params2, &P);
  const VectorX w = P.transpose() * (s.z2 - s.z1);
  st.nullres.push_back((s.z1 + P * w - s.z2).lpNorm<Eigen::Infinity>() /
                       std::max(s.z2.lpNorm<Eigen::Infinity>(), 1e-12));
  const bool edge_form = params2.method == contact::Phase2Method::kNewton;
  const contact::DenseQp qp2 =
      edge_form ? contact::BuildPhase2EdgeQp(problem, s.z1, s.x1, params2) : qp_w;
  const reference::ReferenceResult b = solver.Solve(qp2);
  const bool ok2 = Accept(qp2, b);
  // The QPs drop a constant: ½‖a‖² in the generator form, ½‖x*‖² + ½ε‖z*‖²
  // in the w form; scale2 below is Phase II's full objective.
  const double f2 = edge_form ? qp2.Objective(s.beta2) : qp2.Objective(w);
  const double scale2 = std::abs(s.phase2_objective) + 1e-300;  // ½‖x‖² + ½ε‖z‖²
  if (ok2) {
    st.rel2.push_back(std::abs(b.objective - f2) / scale2);
    st.ex2.push_back((f2 - b.objective) / scale2);
    if (st.ex2.back() > kSuboptimal) {
      ++st.worse2;
      if (st.notes++ < kMaxNotes) {
        Note(log, std::string(name) + " " + spec.name + " n=" + std::to_string(n) + " tick " +
                      std::to_string(s.tick) +
                      " phase2: Lemke's objective exceeds the reference's by " +
                      std::to_string(st.ex2.back()) + " of its scale");
      }
    }
  }
  st.viol.push_back(b.max_violation);
  st.t2.push_back(1e6 * b.seconds);
  st.call2.push_back(1e6 * b.solver_seconds);
  st.i2.push_back(b.iterations);
  st.tt.push_back(1e6 * (a.seconds + b.seconds));
  st.it.push_back(a.iterations + b.iterations);
  st.fail2 += !ok2;
  st.failt += !(ok1 && ok2);
  if (!ok2 && st.notes++ < kMaxNotes) {
    Note(log, std::string(name) + " " + spec.name + " n=" + std::to_string(n) + " tick " +
                  std::to_string(s.tick) + " phase2: " + reference::ToString(b.status) + " " +
                  b.message + " violation " + std::to_string(b.max_violation));
  }
}

/// The reference's records (phase1, phase2, total) beside Lemke's times.
void AddReferenceRecords(const char* name, Index cap, const CaseSpec& spec, Index n,
                         const LemkeRun& lemke, const ReferenceStats& st, bool budget_hit,
                         std::vector<Record>& records) {
  const Summary l1 = Summarize(lemke.t1), l2 = Summarize(lemke.t2), lt = Summarize(lemke.tt);
  struct Row {
    const char* phase;
    const std::vector<double>& t;
    const std::vector<double>& it;
    long failures;
    double lemke_median;
    const std::vector<double>* rel;
    const std::vector<double>* excess;
    const std::vector<double>* call;
    long worse;
  };
  for (const Row& row :
       {Row{"phase1", st.t1, st.i1, st.fail1, l1.median, &st.rel1, &st.ex1, &st.call1, st.worse1},
        Row{"phase2", st.t2, st.i2, st.fail2, l2.median, &st.rel2, &st.ex2, &st.call2, st.worse2},
        Row{"total", st.tt, st.it, st.failt, lt.median, nullptr, nullptr, nullptr,
            st.worse1 + st.worse2}}) {
    Record r;
    r.case_name = spec.name;
    r.contacts = static_cast<long>(n);
    r.solver = name;
    r.phase = row.phase;
    r.time_us = Summarize(row.t);
    r.work = Summarize(row.it);
    r.failures = row.failures;
    if (row.lemke_median > 0 && r.time_us.count > 0)
      r.extra["ratio_vs_stance"] = r.time_us.median / row.lemke_median;
    if (row.rel && !row.rel->empty()) {
      r.extra["objective_rel_diff_max"] = Max(*row.rel);
      r.extra["objective_rel_diff_median"] = Summarize(*row.rel).median;
      r.extra["stance_excess_max"] = Max(*row.excess);
    }
    if (row.call && !row.call->empty())
      r.extra["solver_call_median_us"] = Summarize(*row.call).median;
    if (std::string(row.phase) == "phase2" && !st.nullres.empty())
      r.extra["stance_nullspace_residual_max"] = Max(st.nullres);
    if (std::string(row.phase) == "total") r.extra["max_violation_max"] = Max(st.viol);
    r.extra["stance_suboptimal"] = row.worse;
    r.extra["samples_cap"] = cap;
    if (budget_hit) r.extra["stopped_by_budget"] = true;
    records.push_back(std::move(r));
  }
}

template <typename Solver>
void RunReference(const char* name, Solver& solver, Index cap, const CaseSpec& spec,
                  const synthetic::StandingSequence& seq, const LemkeRun& lemke,
                  const BenchOptions& o, std::vector<Record>& records, CaseLog& log) {
  const Index n = seq.contacts();
  const Index k0 = FirstTick(seq, o);
  const contact::Phase2Parameters params2 = Phase2Params(o);
  const std::size_t every =
      std::max<std::size_t>(1, (lemke.samples.size() + static_cast<std::size_t>(cap) - 1) /
                                   static_cast<std::size_t>(std::max<Index>(cap, 1)));
  ReferenceStats st;
  bool budget_hit = false;
  ContactProblem problem;
  const Stopwatch budget;
  for (std::size_t j = 0; j < lemke.samples.size(); j += every) {
    if (budget.Seconds() > o.reference_budget) {
      budget_hit = true;
      break;
    }
    const StoredSample& s = lemke.samples[j];
    seq.Fill(k0 + s.tick, problem);
    reference::ReferenceResult a;
    const bool ok1 = ComparePhase1(name, solver, spec, n, problem, s, log, st, a);
    if (!s.phase2_ok) continue;
    ComparePhase2(name, solver, spec, n, problem, s, params2, a, ok1, log, st);
  }
  AddReferenceRecords(name, cap, spec, n, lemke, st, budget_hit, records);
}

}  // namespace

std::string AddGrowthExponents(std::vector<Record>& records) {
  std::string summary;
  for (const char* phase : {"phase1", "phase2", "total"}) {
    std::vector<Record*> rows;
    for (Record& r : records) {
      if (r.case_name == "sole_contacts" && r.solver == "stance" && r.phase == phase)
        rows.push_back(&r);
    }
    if (rows.size() < 2) continue;
    auto slope = [&](auto value) {
      double sx = 0, sy = 0, sxx = 0, sxy = 0;
      for (const Record* r : rows) {
        const double x = std::log(static_cast<double>(r->contacts));
        const double y = std::log(std::max(value(*r), 1e-3));
        sx += x, sy += y, sxx += x * x, sxy += x * y;
      }
      const double k = static_cast<double>(rows.size());
      return (k * sxy - sx * sy) / (k * sxx - sx * sx);
    };
    const double a = slope([](const Record& r) { return r.time_us.median; });
    const double b = slope([](const Record& r) { return r.time_us.max; });
    for (Record* r : rows) {
      r->extra["growth_exponent_median"] = a;
      r->extra["growth_exponent_max"] = b;
    }
    char line[160];
    std::snprintf(line, sizeof line, "%s%s ~ n^%.2f (median), n^%.2f (max)",
                  summary.empty() ? "" : "; ", phase, a, b);
    summary += line;
  }
  return summary.empty()
             ? summary
             : "stance cost growth over sole_contacts (log-log slope): " + summary + "\n";
}

double StartTime(std::uint64_t seed) {
  if (seed == 0) return 0.0;
  std::mt19937_64 rng(seed);
  return static_cast<double>(rng() >> 11) * 0x1.0p-53 * 4.0;  // within two sway periods
}

void RunCase(const CaseSpec& spec, const BenchOptions& o, std::vector<Record>& records,
             CaseLog& log) {
  const synthetic::StandingSequence seq = MakeSequence(spec);
  const LemkeRun lemke = RunLemke(spec, seq, o, log);
  AddLemkeRecords(spec, seq.contacts(), lemke, o, records);
  if (log.keep_ticks) {
    for (std::size_t k = 0; k < lemke.t1.size(); ++k) {
      log.ticks.push_back({"stance", spec.name, static_cast<long>(seq.contacts()), static_cast<long>(k),
                           lemke.t1[k], lemke.t2[k], static_cast<int>(lemke.p1[k]),
                           static_cast<int>(lemke.p2[k])});
    }
  }
  RunSameTick(spec, seq, lemke, o, records, log);
  RunDensePhase1(spec, seq, lemke, o, records, log);
  RunLemkePhase2(spec, seq, lemke, o, records, log);
  if (!o.references) return;
  reference::IpoptQpSolver ipopt;
  RunReference("ipopt", ipopt, o.ipopt_samples, spec, seq, lemke, o, records, log);
  reference::DantzigQpSolver dantzig;
  RunReference("ode_dantzig", dantzig, o.ode_samples, spec, seq, lemke, o, records, log);
}

}  // namespace stance::bench

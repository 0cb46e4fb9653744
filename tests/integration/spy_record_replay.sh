#!/usr/bin/env bash
# stance-spy (issue 5) against a running set, then record and replay: while
# the lockstep set stands (deploy/sets/local-lockstep.json, 20 simulated s),
# stance-spy from another process records stance/contact_problem, measures
# the per-stage latency table and the rates, lists the participants and their
# topics and echoes commands as JSON. (Lockstep runs faster than real time:
# 12 s once ended, at a real-time factor of about 1.3, before the last spy
# command had started; the steps take about 9 s of wall time.) Then the recording is replayed twice into
# a stance-phase1 of its own (another domain): every tick is answered and
# both replays give the same outputs to rounding (deploy/compare-replay; the
# first tick, repeated until the stage answers, may leave a warm start one
# replay has and the other not: 1.4e-14 N·m seen).
#   spy_record_replay.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
SPY="$BIN/stance-spy"
[ -x "$SPY" ] || { it_log "FAIL: $SPY not built"; exit 1; }
REPLAY_DOMAIN=$((DOMAIN + 100))

start_set "$SETS/local-lockstep.json" --timing lockstep --duration 20
"$SPY" --domain "$DOMAIN" record --out "$logs/problems.rec" --topic stance/contact_problem --count 300 --seconds 10 \
  >"$logs/spy-record.json" 2>"$logs/spy-record.log"
"$SPY" --domain "$DOMAIN" latency --seconds 1.1 --json >"$logs/spy-latency.jsonl" 2>"$logs/spy-latency.log"
"$SPY" --domain "$DOMAIN" rates --seconds 2.1 --json >"$logs/spy-rates.jsonl" 2>"$logs/spy-rates.log"
"$SPY" --domain "$DOMAIN" topics --seconds 4 >"$logs/spy-topics.json" 2>"$logs/spy-topics.log"
"$SPY" --domain "$DOMAIN" echo stance/joint_command --count 3 --seconds 10 >"$logs/spy-echo.jsonl" 2>"$logs/spy-echo.log"
alive_after_spies=$(set_alive)
finish_set

for run in a b; do
  "$BIN/stance-phase1" --domain "$REPLAY_DOMAIN" --name "phase1-replay-$run" >"$logs/phase1-replay-$run.log" 2>&1 &
  p1=$!
  "$SPY" --domain "$REPLAY_DOMAIN" replay "$logs/problems.rec" --expect stance/phase1_solution \
    --out "$logs/replay-$run.jsonl" >"$logs/replay-$run.json" 2>"$logs/replay-$run.log"
  echo $? >"$logs/replay-$run.rc"
  kill -TERM "$p1"; wait "$p1" 2>/dev/null
done
"$PY" "$REPO/deploy/compare-replay" "$logs/replay-a.jsonl" "$logs/replay-b.jsonl" --tolerance 1e-9 \
  >"$logs/compare.json" 2>"$logs/compare.log"
echo $? >"$logs/compare.rc"
for f in spy-topics.json spy-record.json replay-a.json replay-b.json compare.json; do
  it_log "$f: $(head -c 1500 "$logs/$f" | tr '\n' ' ')"
done

J='(lambda f: json.load(open(os.path.join(logs, f))))'
JL='(lambda f: [json.loads(l) for l in open(os.path.join(logs, f)) if l.strip()])'
check "the set stood (launcher exit 0)" 'rc == 0 and S.get("verdict") == "stood"'
check "the set was still running when the last spy ended" "$alive_after_spies == 1"
check "topics: the five stage participants, each writing its topic" \
  'all(any(p["participant"] == "stance/" + n and any(w.startswith(t) for w in p["writes"]) for p in '"$J"'("spy-topics.json")["participants"]) for n, t in (("sim", "stance/robot_state"), ("estimator", "stance/contact_problem"), ("phase1", "stance/phase1_solution"), ("phase2", "stance/phase2_solution"), ("actuation", "stance/joint_command")))'
check "echo: 3 JointCommand samples as JSON, ticks increasing, 12 torques each" \
  'len('"$JL"'("spy-echo.jsonl")) == 3 and all(len(r["sample"]["tau"]) == 12 for r in '"$JL"'("spy-echo.jsonl")) and [r["sample"]["header"]["tick"] for r in '"$JL"'("spy-echo.jsonl")] == sorted(r["sample"]["header"]["tick"] for r in '"$JL"'("spy-echo.jsonl"))'
check "rates: joint_command and robot_state over 100 Hz in the last second" \
  ''"$JL"'("spy-rates.jsonl")[-1]["hz"]["stance/joint_command"] > 100 and '"$JL"'("spy-rates.jsonl")[-1]["hz"]["stance/robot_state"] > 100'
check "latency: every stage and hop measured over > 100 commands" \
  'all(v["count"] > 100 and v["median"] > 0 for k, v in '"$JL"'("spy-latency.jsonl")[-1]["latency_us"].items())'
check "record: 300 contact problems" "$J"'("spy-record.json")["samples"] == 300'
check "replay: both runs answered all 300 ticks (exit 0)" \
  'all(open(os.path.join(logs, "replay-%s.rc" % r)).read().strip() == "0" and '"$J"'("replay-%s.json" % r)["answered"] == 300 for r in "ab")'
check "compare: the same outputs tick by tick, to rounding (1e-9)" \
  'open(os.path.join(logs, "compare.rc")).read().strip() == "0" and '"$J"'("compare.json")["compared"] == 300 and '"$J"'("compare.json")["fields"]["x"]["max_abs_diff"] <= 1e-9'
it_finish

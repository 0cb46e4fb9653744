#!/usr/bin/env bash
# A participant that joins a running set finds it within a second, over UDP:
# while the lockstep set stands (deploy/sets/local-lockstep.json over UDP
# loopback), four stance-spy processes join one after the other; each must
# see its first command, and a fifth must discover all five
# stage participants, within 1 s of its start. A newcomer can miss the
# answers to its first announcement (Fast DDS 2.9 sends it before it
# registers its receivers) and then waits for the others' next periodic
# announcement: 2.4-3.0 s with Fast DDS's default period of 3 s (15 of 20
# joins over UDP failed so), 0.35 s at most with stance's 250 ms
# (deploy/qos/stance_profiles.xml, "Participant discovery"). The same wait
# delays a hot-swapped stage's takeover.
# The set runs 16 simulated s: in lockstep it can run faster than real time
# (real-time factor 1.3 in CI), and the five spies need about 6-7 s of wall
# time; a spy that joins after the set stopped finds nothing, so the test
# also checks that the set was still running when the last spy ended.
#   join_running_set.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
SPY="$BIN/stance-spy"
[ -x "$SPY" ] || { it_log "FAIL: $SPY not built"; exit 1; }

start_set "$SETS/local-lockstep.json" --timing lockstep --duration 16 --transport udp
for i in 1 2 3 4; do
  "$SPY" --domain "$DOMAIN" --transport udp latency --seconds 1.05 --json \
    >"$logs/join-$i.jsonl" 2>"$logs/join-$i.log"
done
"$SPY" --domain "$DOMAIN" --transport udp topics --seconds 1.05 >"$logs/join-topics.json" 2>"$logs/join-topics.log"
alive_after_spies=$(set_alive)
finish_set
for i in 1 2 3 4; do
  it_log "join $i: $("$PY" -c 'import json,sys; l=[json.loads(x) for x in open(sys.argv[1]) if x.strip()]; print({k: l[-1][k] for k in ("t_s", "commands", "first_command_s")} if l else "no output")' "$logs/join-$i.jsonl")"
done
it_log "join-topics.json: $(head -c 1500 "$logs/join-topics.json" | tr '\n' ' ')"

JL='(lambda f: [json.loads(l) for l in open(os.path.join(logs, f)) if l.strip()])'
check "the set stood (launcher exit 0)" 'rc == 0 and S.get("verdict") == "stood"'
check "the set was still running when the last spy ended" "$alive_after_spies == 1"
for i in 1 2 3 4; do
  check "spy $i: its first command within 1 s of its start" \
    ''"$JL"'("join-'$i'.jsonl")[-1]["first_command_s"] is not None and '"$JL"'("join-'$i'.jsonl")[-1]["first_command_s"] < 1.0'
done
check "spy 5: every stage participant discovered within 1 s of its start" \
  '{"stance/actuation", "stance/estimator", "stance/phase1", "stance/phase2", "stance/sim"} <= {p["participant"] for p in json.load(open(os.path.join(logs, "join-topics.json")))["participants"] if p["discovered_s"] < 1.0}'
it_finish

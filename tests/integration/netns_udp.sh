#!/usr/bin/env bash
# The set on two "hosts": the simulator in one network namespace, the four
# controller stages in another, joined by a veth pair (deploy/netns.sh), over
# the UDP transport (deploy/sets/netns-udp.json), lockstep, 5 s: the robot
# stands. The namespaces get a prefix of this test's own, so parallel runs do
# not clash. Without root / CAP_NET_ADMIN the test is skipped (exit 77).
#   netns_udp.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

NETNS="$REPO/deploy/netns.sh"
prefix="sit$$"
it_netns_up "$prefix"
"$NETNS" check --prefix "$prefix" || { it_log "FAIL: UDP across the namespaces does not work"; exit 1; }

run_set "$SETS/netns-udp.json" --timing lockstep --duration 5 \
  --netns plant="$prefix-plant" --netns controller="$prefix-ctrl"
show_results

check "launcher exit 0" 'rc == 0'
check "nothing crashed, every stage stopped cleanly" \
  'L["crashed"] == [] and all(s["exit_code"] == 0 for s in L["stages"])'
check "the simulator ran in '$prefix'-plant, the controllers in '$prefix'-ctrl" \
  'stage("sim")["netns"] == "'$prefix'-plant" and all(stage(n)["netns"] == "'$prefix'-ctrl" for n in ("estimator", "phase1", "phase2", "actuation")) and all(s["command"][:4] == ["ip", "netns", "exec", s["netns"]] for s in L["stages"])'
check "every stage used the udp transport" \
  'all(s["command"][s["command"].index("--transport") + 1] == "udp" for s in L["stages"])'
check "summary: verdict stood" 'S.get("verdict") == "stood"'
check "summary: missed_ticks 0" 'S.get("missed_ticks") == 0'
for st in estimator phase1 phase2 actuation; do
  check "summary: $st latency median_us > 0" 'get(S, "latency.'$st'.median_us", 0) > 0'
done
it_finish

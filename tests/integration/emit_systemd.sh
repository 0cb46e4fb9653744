#!/usr/bin/env bash
# stance-launch SET --emit-systemd DIR (issue 22, docs/launch.md "systemd
# units"): one service per stage and a target, which systemd-analyze verify
# accepts with no warning; Restart=on-failure, the stage's SCHED_FIFO
# priority and CPUs, its network namespace, the set's environment and QoS,
# the simulator ordered after the controllers. No process is started.
#   emit_systemd.sh BUILD_BIN_DIR
set -u
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
bin=${1:?usage: emit_systemd.sh BUILD_BIN_DIR}
launch="$repo/deploy/stance-launch"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0 checks=0
check() {  # check WHAT COMMAND...
  local what=$1
  shift
  checks=$((checks + 1))
  if "$@" >/dev/null 2>&1; then
    echo "ok    $what"
  else
    echo "FAIL  $what"
    fails=$((fails + 1))
  fi
}
command -v systemd-analyze >/dev/null || { echo "FAIL: systemd-analyze not installed (Debian's systemd)"; exit 1; }

# A set with every unit directive in play: FIFO priority, CPUs, a namespace,
# environment, a QoS file (the namespace need not exist to write units).
cat >"$tmp/robot.json" <<JSON
{
  "description": "emit_systemd test set",
  "robot": "$repo/deploy/robots/quadruped.json",
  "qos": "$repo/deploy/qos/stance_profiles.xml",
  "domain": 21, "transport": "udp", "timing": "realtime",
  "env": {"LD_BIND_NOW": "1"},
  "hosts": {"ctrl": {"netns": "stance-ctrl"}},
  "stages": [
    {"name": "estimator", "host": "ctrl", "rt_priority": 60, "cpus": [1]},
    {"name": "phase1", "host": "ctrl", "rt_priority": 60, "cpus": [1], "env": {"MALLOC_ARENA_MAX": "1"}},
    {"name": "phase2", "rt_priority": 60},
    {"name": "actuation", "rt_priority": 70, "cpus": [0, 1]},
    {"name": "sim", "args": ["--duration", "5"]}
  ]
}
JSON
rc=0
out=$("$launch" "$tmp/robot.json" --bin "$bin" --emit-systemd "$tmp/units" --logs /var/log/stance/robot 2>"$tmp/err") || rc=$?
echo "$out"
check "exit 0, six files listed (five services and the target)" test $rc -eq 0 -a "$(wc -l <<<"$out")" -eq 6
u="$tmp/units/stance-robot"
check "systemd-analyze verify: exit 0" systemd-analyze verify "$tmp"/units/*
verify_out=$(systemd-analyze verify "$tmp"/units/* 2>&1)
check "systemd-analyze verify: no warning (got: ${verify_out:-nothing})" test -z "$verify_out"
for st in estimator phase1 phase2 actuation sim; do
  check "$st: Restart=on-failure" grep -q -x "Restart=on-failure" "$u-$st.service"
  grep -q -x "WantedBy=stance-robot.target" "$u-$st.service" || { echo "FAIL  $st: WantedBy"; fails=$((fails + 1)); }
  grep -q -x "PartOf=stance-robot.target" "$u-$st.service" || { echo "FAIL  $st: PartOf"; fails=$((fails + 1)); }
  grep -q "^ExecStart=$bin/stance-$st .*--domain 21 --transport udp" "$u-$st.service" ||
    { echo "FAIL  $st: ExecStart"; fails=$((fails + 1)); }
  grep -q -x "Environment=FASTRTPS_DEFAULT_PROFILES_FILE=$repo/deploy/qos/stance_profiles.xml" "$u-$st.service" ||
    { echo "FAIL  $st: the QoS file"; fails=$((fails + 1)); }
  grep -q -x "Environment=LD_BIND_NOW=1" "$u-$st.service" || { echo "FAIL  $st: the set's env"; fails=$((fails + 1)); }
  grep -q -x "LogsDirectory=stance/robot" "$u-$st.service" || { echo "FAIL  $st: LogsDirectory"; fails=$((fails + 1)); }
done
check "actuation: SCHED_FIFO 70 on CPUs 0 1" \
  grep -q -x "CPUSchedulingPriority=70" "$u-actuation.service"
grep -q -x "CPUSchedulingPolicy=fifo" "$u-actuation.service" && grep -q -x "CPUAffinity=0 1" "$u-actuation.service" ||
  { echo "FAIL  actuation: policy or CPUs"; fails=$((fails + 1)); }
check "actuation: the kernel's guard on a real-time stage, 5 s soft, 6 s hard (the default rt_guard_s)" \
  grep -q -x "LimitRTTIME=5000000:6000000" "$u-actuation.service"
check "sim: no priority, no guard" bash -c "! grep -q 'LimitRTTIME' '$u-sim.service'"
check "phase1: in the namespace, its own env, CPU 1" grep -q -x "NetworkNamespacePath=/run/netns/stance-ctrl" "$u-phase1.service"
grep -q -x "Environment=MALLOC_ARENA_MAX=1" "$u-phase1.service" && grep -q -x "CPUAffinity=1" "$u-phase1.service" ||
  { echo "FAIL  phase1: env or CPUs"; fails=$((fails + 1)); }
check "phase1: started directly, not through ip netns exec" bash -c "! grep -q 'ip netns' '$u-phase1.service'"
check "sim: ordered after the four controller services" \
  grep -q -x "After=stance-robot-estimator.service stance-robot-phase1.service stance-robot-phase2.service stance-robot-actuation.service" "$u-sim.service"
check "sim: its summary and telemetry in the units' log folder" grep -q -- "--summary /var/log/stance/robot/summary.json" "$u-sim.service"
check "the target wants the five services and is wanted by multi-user.target" \
  grep -q -x "Wants=stance-robot-estimator.service stance-robot-phase1.service stance-robot-phase2.service stance-robot-actuation.service stance-robot-sim.service" "$tmp/units/stance-robot.target"
grep -q -x "WantedBy=multi-user.target" "$tmp/units/stance-robot.target" || { echo "FAIL  target WantedBy"; fails=$((fails + 1)); }

# The shipped sets, as they are.
for set in local-lockstep local-realtime local-failover netns-udp local-secure; do
  rm -rf "$tmp/shipped"
  "$launch" "$repo/deploy/sets/$set.json" --bin "$bin" --emit-systemd "$tmp/shipped" --security "$tmp" >/dev/null 2>&1 ||
    { echo "FAIL  $set: --emit-systemd"; fails=$((fails + 1)); continue; }
  out=$(systemd-analyze verify "$tmp"/shipped/* 2>&1); rc=$?
  check "$set: units verified (exit $rc${out:+: $out})" test $rc -eq 0 -a -z "$out"
done

# Bad input: a stage's cpus, an unwritable folder.
printf '{"stages": [{"name": "sim", "cpus": "1"}]}' >"$tmp/bad.json"
rc=0; err=$("$launch" "$tmp/bad.json" --emit-systemd "$tmp/x" 2>&1) || rc=$?
check "cpus not a list: exit 2 naming stages[0].cpus ($err)" bash -c "[ $rc -eq 2 ] && grep -q 'cpus' <<<'$err'"
rc=0; err=$("$launch" "$tmp/robot.json" --bin "$bin" --emit-systemd /proc/stance-units 2>&1) || rc=$?
check "unwritable folder: exit 1 naming it ($err)" bash -c "[ $rc -eq 1 ] && grep -q '/proc/stance-units' <<<'$err'"

echo "emit_systemd: $((checks - fails + 0)) of $checks checks passed, $fails failed"
[ "$fails" -eq 0 ]

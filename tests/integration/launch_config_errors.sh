#!/usr/bin/env bash
# stance-launch's config checks and --dry-run, no processes started: every
# bad config exits 2 with a message naming the file and the key; the shipped
# set configs are valid and produce the expected commands.
set -u
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
PY=$( [ -x /usr/bin/python3 ] && echo /usr/bin/python3 || command -v python3 )
launch="$repo/deploy/stance-launch"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
expect() {  # expect CODE STDERR_REGEX CONFIG_JSON [launcher args]
  local code=$1 re=$2 json=$3
  shift 3
  printf '%s\n' "$json" > "$tmp/set.json"
  local rc=0 err
  err=$("$PY" "$launch" "$tmp/set.json" --bin "$tmp/bin" --logs "$tmp/logs" --dry-run "$@" 2>&1 >/dev/null) || rc=$?
  if [ $rc -ne "$code" ] || ! grep -Eq -- "$re" <<<"$err"; then
    echo "FAIL: $json $*: exit $rc (want $code), stderr: $err (want /$re/)"
    fails=$((fails + 1))
  else
    echo "ok    exit $code /$re/"
  fi
}
expect 2 "set\.json: unknown key 'dration'" '{"dration": 5, "stages": [{"name": "sim"}]}'
expect 2 "set\.json: unknown key 'hots' in stages\[1\]" '{"stages": [{"name": "phase1"}, {"name": "sim", "hots": "a"}]}'
expect 2 "set\.json: unknown key 'sshh' in hosts\.a" '{"hosts": {"a": {"sshh": "x"}}, "stages": [{"name": "sim", "host": "a"}]}'
expect 2 "set\.json: 'hosts\.a\.ssh' must be an ssh destination, user@address" '{"hosts": {"a": {"ssh": "root@bad host"}}, "stages": [{"name": "sim", "host": "a"}]}'
expect 2 "set\.json: 'hosts\.a': both netns and ssh" '{"hosts": {"a": {"ssh": "root@h", "netns": "n"}}, "stages": [{"name": "sim", "host": "a"}]}'
expect 2 "set\.json: 'hosts\.a\.bin' must be an absolute path on that host" '{"hosts": {"a": {"ssh": "root@h", "bin": "build/bin"}}, "stages": [{"name": "sim", "host": "a"}]}'
expect 2 "set\.json: 'hosts\.a\.ssh_options': only for a host reached by ssh" '{"hosts": {"a": {"netns": "n", "ssh_options": ["-p", "22"]}}, "stages": [{"name": "sim", "host": "a"}]}'
expect 2 "set\.json: 'hosts\.a\.ssh_options' must be a list of strings" '{"hosts": {"a": {"ssh": "root@h", "ssh_options": "-p 22"}}, "stages": [{"name": "sim", "host": "a"}]}'
expect 2 "set\.json: stage 'sim': host 'b' is not in 'hosts'" '{"hosts": {"a": {}}, "stages": [{"name": "sim", "host": "b"}]}'
expect 2 "set\.json: 'timing' must be lockstep or realtime" '{"timing": "fast", "stages": [{"name": "sim"}]}'
expect 2 "set\.json: 'domain' must be an integer" '{"domain": "4", "stages": [{"name": "sim"}]}'
expect 2 "set\.json: stage 'solver': key 'kind' missing" '{"stages": [{"name": "solver"}]}'
expect 2 "set\.json: two stages named 'phase1'" '{"stages": [{"name": "phase1"}, {"name": "phase1"}]}'
expect 2 "set\.json: 2 stages of kind 'sim'" '{"stages": [{"name": "sim"}, {"name": "plant", "kind": "sim"}]}'
expect 2 "set\.json:2:[0-9]+: JSON parse error" '{"stages": [{"name": "sim"}],
  "duration": }'
expect 2 "set\.json: missing key 'stages'" '{"domain": 3}'
expect 2 "--kill phase9@3: no stage 'phase9'" '{"stages": [{"name": "sim"}]}' --kill phase9@3
expect 2 "--kill sim: expected STAGE@SECONDS" '{"stages": [{"name": "sim"}]}' --kill sim
expect 2 "--restart phase1@2: 'phase1' is not the simulator stage" '{"stages": [{"name": "phase1"}, {"name": "sim"}]}' --restart phase1@2
expect 2 "--restart sim: expected SIM@SECONDS" '{"stages": [{"name": "sim"}]}' --restart sim
expect 2 "--netns x=ns1: .* has no host 'x'" '{"stages": [{"name": "sim"}]}' --netns x=ns1
# Valid: the command of each stage (controllers first, the simulator last).
printf '%s\n' '{"robot": "r.json", "domain": 7, "transport": "shm", "timing": "lockstep", "duration": 2, "motion": "sway",
  "hosts": {"p": {"netns": "nsp"}},
  "stages": [{"name": "sim", "host": "p"}, {"name": "estimator", "args": ["--verbose"], "env": {"X": "{logs}"}},
             {"name": "phase2b", "kind": "phase2", "args": ["--strength", "20"]}]}' > "$tmp/set.json"
out=$("$PY" "$launch" "$tmp/set.json" --bin /opt/b --logs /tmp/L --dry-run --duration 3 2>/dev/null)
want="X=/tmp/L /opt/b/stance-estimator --domain 7 --transport shm --name estimator --robot $tmp/r.json --motion sway --verbose
/opt/b/stance-phase2 --domain 7 --transport shm --name phase2b --strength 20
ip netns exec nsp /opt/b/stance-sim --domain 7 --transport shm --name sim --robot $tmp/r.json --timing lockstep --duration 3.0 --motion sway --summary /tmp/L/summary.json --telemetry /tmp/L/telemetry.csv"
if [ "$out" = "$want" ]; then echo "ok    --dry-run commands"; else
  echo "FAIL: --dry-run printed:"; echo "$out"; echo "want:"; echo "$want"; fails=$((fails + 1)); fi
# --robot CONFIG replaces the set's robot for the sim, the estimator and actuation.
printf '%s\n' '{}' > "$tmp/other robot.json"
out=$("$PY" "$launch" "$tmp/set.json" --bin /opt/b --logs /tmp/L --dry-run --robot "$tmp/other robot.json" 2>/dev/null)
n=$(grep -c -- "--robot '$tmp/other robot.json'" <<<"$out")
if [ "$n" -eq 2 ] && ! grep -q -- "--robot $tmp/r.json" <<<"$out"; then echo "ok    --robot overrides the set's robot"
else echo "FAIL: --robot: $out"; fails=$((fails + 1)); fi
expect 2 "--robot nope\.json: no such file" '{"stages": [{"name": "sim"}]}' --robot nope.json
# DDS Security: every stage gets --security DIR --identity <its kind>; {logs} is the log folder.
expect 2 "set\.json: 'security' must be a folder name" '{"security": 3, "stages": [{"name": "sim"}]}'
printf '%s\n' '{"security": "{logs}/sec", "stages": [{"name": "phase2b", "kind": "phase2"}, {"name": "sim"}]}' > "$tmp/set.json"
out=$("$PY" "$launch" "$tmp/set.json" --bin /opt/b --logs /tmp/L --dry-run 2>/dev/null)
want="/opt/b/stance-phase2 --name phase2b --security /tmp/L/sec --identity phase2
/opt/b/stance-sim --name sim --security /tmp/L/sec --identity sim --summary /tmp/L/summary.json --telemetry /tmp/L/telemetry.csv"
if [ "$out" = "$want" ]; then echo "ok    --dry-run commands with security"; else
  echo "FAIL: --dry-run with security printed:"; echo "$out"; echo "want:"; echo "$want"; fails=$((fails + 1)); fi
out=$("$PY" "$launch" "$tmp/set.json" --bin /opt/b --logs /tmp/L --dry-run --security "" 2>/dev/null)
if ! grep -q -- "--security" <<<"$out"; then echo "ok    --security '' turns it off"; else
  echo "FAIL: --security '': $out"; fails=$((fails + 1)); fi
out=$(cd "$tmp" && "$PY" "$launch" "$tmp/set.json" --bin /opt/b --logs /tmp/L --dry-run --security mine 2>/dev/null)
if [ "$(grep -c -- "--security $tmp/mine --identity" <<<"$out")" -eq 2 ]; then echo "ok    --security DIR, relative to the working directory"; else
  echo "FAIL: --security mine: $out"; fails=$((fails + 1)); fi
# Found by deploy/fuzz-programs (each was a Python traceback, or accepted): exit 2, file and key named.
expect 2 "set\.json: 'stages\[0\]\.host' must be a host name" '{"stages": [{"name": "sim", "host": ["a"]}]}'
expect 2 "set\.json: 'duration' must be a positive number of seconds, got Infinity" '{"duration": 1e400, "stages": [{"name": "sim"}]}'
expect 2 "set\.json: 'stop_timeout' must be a positive number of seconds, got NaN" '{"stop_timeout": NaN, "stages": [{"name": "sim"}]}'
expect 2 "set\.json: 'rt_guard_s' must be a number of seconds ≥ 0 \(0: no guard\), got -1" '{"rt_guard_s": -1, "stages": [{"name": "sim"}]}'
expect 2 "set\.json: 'env' must be an object of strings \(variable names without '='\)" '{"env": {"A=B": "1"}, "stages": [{"name": "sim"}]}'
expect 2 "set\.json: 'stages\[0\]\.args\[0\]': a string with a NUL character" '{"stages": [{"name": "sim", "args": ["a\u0000b"]}]}'
expect 2 "set\.json: the top level \(the set config\) must be an object, got an array" '[{"name": "sim"}]'
expect 2 "set\.json: 'stages\[1\]' must be an object, got a string" '{"stages": [{"name": "sim"}, "phase1"]}'
expect 2 "set\.json: JSON nested too deeply" "$(printf '%.0s[' $(seq 1 100000))"
expect 2 "set\.json:1:13: not UTF-8 text: byte 0xff at offset 12" "$(printf '{"stages": "\xff"}')"
expect 2 "set\.json: unknown key 'ti\\\\u2028mi' \(allowed" '{"ti\u2028mi": 1, "stages": [{"name": "sim"}]}'
for f in "$repo"/deploy/sets/*.json; do
  if "$PY" "$launch" "$f" --dry-run --bin /opt/b --logs /tmp/L >/dev/null 2>&1; then echo "ok    $(basename "$f") is valid"
  else echo "FAIL: $f: $("$PY" "$launch" "$f" --dry-run --bin /opt/b --logs /tmp/L 2>&1 >/dev/null)"; fails=$((fails + 1)); fi
done
[ $fails -eq 0 ]

#!/usr/bin/env bash
# A set whose simulator lives on a host reached over ssh (issue 22): an
# OpenSSH server in the "plant" network namespace of a deploy/netns.sh pair,
# with a key made for this run; the launcher and the controller stages in the
# "ctrl" namespace, the sim started by `ssh root@10.77.0.1` through the veth
# pair, over UDP. Run 1: the robot stands, 0 missed ticks, the remote log
# folder is copied back (summary.json, telemetry.csv). Run 2: the remote
# simulator killed on its host (SIGKILL over ssh, not by the launcher) is
# reported as killed by signal 9 within a second. Then bad hosts: an
# unreachable one and a missing remote program, exit 1 naming the host.
# Needs root (netns, sshd): skipped (77) without.
#   ssh_host.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"

prefix="ssh$$"
SSHD=/usr/sbin/sshd
it_netns_up "$prefix"
[ -x "$SSHD" ] || { it_log "FAIL: $SSHD missing (Debian's openssh-server: deploy/install-deps.sh)"; exit 1; }

# The plant's sshd: its own host key, this run's client key, port 2222.
k="$logs/ssh"
mkdir -p "$k" /run/sshd
ssh-keygen -q -t ed25519 -N '' -f "$k/host_key"
ssh-keygen -q -t ed25519 -N '' -f "$k/client_key"
cp "$k/client_key.pub" "$k/authorized_keys"
cat >"$k/sshd_config" <<CFG
Port 2222
ListenAddress 10.77.0.1
HostKey $k/host_key
AuthorizedKeysFile $k/authorized_keys
PasswordAuthentication no
KbdInteractiveAuthentication no
PermitRootLogin prohibit-password
UsePAM no
StrictModes no
PidFile $k/sshd.pid
CFG
ip netns exec "$prefix-plant" "$SSHD" -f "$k/sshd_config" -E "$k/sshd.log" ||
  { it_log "FAIL: sshd did not start: $(tail -3 "$k/sshd.log")"; exit 1; }
# Before the namespaces go (hooks run in order): sshd first.
it_cleanup_hooks=("kill \$(cat '$k/sshd.pid' 2>/dev/null) 2>/dev/null; sleep 0.2" "${it_cleanup_hooks[@]}")
OPTS='"-i", "'$k'/client_key", "-p", "2222", "-o", "StrictHostKeyChecking=no", "-o", "UserKnownHostsFile=/dev/null", "-o", "LogLevel=ERROR"'
SSH=(ssh -o BatchMode=yes -i "$k/client_key" -p 2222 -o StrictHostKeyChecking=no -o UserKnownHostsFile=/dev/null -o LogLevel=ERROR root@10.77.0.1)
for _ in $(seq 1 50); do ip netns exec "$prefix-ctrl" "${SSH[@]}" true 2>/dev/null && break; sleep 0.1; done

write_set() {  # write_set FILE SSH_DEST BIN
  cat >"$1" <<JSON
{
  "description": "sim on host plant, reached by ssh; the controllers here",
  "robot": "$REPO/deploy/robots/quadruped.json",
  "transport": "udp", "timing": "lockstep", "motion": "sway",
  "hosts": {"plant": {"ssh": "$2", "bin": "$3", "logs": "$logs/remote", "ssh_options": [$OPTS]}},
  "stages": [
    {"name": "estimator", "ready": "INFO ready"}, {"name": "phase1", "ready": "INFO ready"},
    {"name": "phase2", "ready": "INFO ready"}, {"name": "actuation", "ready": "INFO ready"},
    {"name": "sim", "host": "plant", "ready": "controller found"}
  ]
}
JSON
}
launch_in_ctrl() {  # the launcher (and so the controller stages) in the ctrl namespace
  ip netns exec "$prefix-ctrl" "$PY" "$LAUNCH" "$@" --bin "$BIN" --domain "$DOMAIN" --quiet
}
write_set "$logs/set.json" root@10.77.0.1 "$BIN"

# 0. --dry-run: the exact remote command.
dry=$(launch_in_ctrl "$logs/set.json" --logs "$logs" --dry-run 2>&1) || true
echo "$dry" | tail -1
printf '%s\n' "$dry" >"$logs/dry-run.out"
check "--dry-run prints the sim's ssh command: BatchMode, the host, the remote program and log folder" \
  'any(l.startswith("ssh -o BatchMode=yes") and "root@10.77.0.1" in l and "'$BIN'/stance-sim --domain" in l and "cd '$logs'/remote" in l for l in open(os.path.join(logs, "dry-run.out")))'

# 1. The set stands, the sim over ssh.
it_log "run 1: stance-launch set.json (sim over ssh) --duration 4"
launch_rc=0
launch_in_ctrl "$logs/set.json" --logs "$logs" --duration 4 || launch_rc=$?
show_results
check "launcher exit 0, nothing crashed" 'rc == 0 and L["crashed"] == []'
check "summary: verdict stood, 4000 ticks, 0 missed" \
  'S.get("verdict") == "stood" and S.get("ticks") == 4000 and S.get("missed_ticks") == 0'
check "the sim was started by ssh to root@10.77.0.1, the controllers here" \
  'stage("sim")["command"][0] == "ssh" and "root@10.77.0.1" in stage("sim")["command"] and all(stage(n)["command"][0].endswith("stance-" + n) for n in ("estimator", "phase1", "phase2", "actuation"))'
check "the sim's output came back through ssh (its ready line and its remote pid in sim.log)" \
  '"controller found" in log("sim") and "# stance-launch: remote pid" in log("sim") and stage("sim")["remote_pid"] is not None'
check "the remote log folder was copied back into <logs>/plant (summary.json, telemetry.csv)" \
  'os.path.isfile(os.path.join(logs, "plant", "summary.json")) and os.path.isfile(os.path.join(logs, "plant", "telemetry.csv")) and os.path.isfile(os.path.join(logs, "telemetry.csv"))'
check "the sim's exit status came from its host (exit 0 after the remote exit line)" \
  'stage("sim")["exit_code"] == 0 and "# stance-launch: remote exit 0" in log("sim")'

# 2. The remote sim killed on its host: reported like a local crash, within 1 s.
mkdir -p "$logs/run1" && mv "$logs"/*.log "$logs/launch.json" "$logs/summary.json" "$logs/run1/" 2>/dev/null
it_log "run 2: the remote sim killed with SIGKILL on its host at about 1.5 s"
launch_in_ctrl "$logs/set.json" --logs "$logs" --duration 30 &
set_pid=$!
remote_pid=""
for _ in $(seq 1 300); do
  grep -q "controller found" "$logs/sim.log" 2>/dev/null && break
  sleep 0.1
done
sleep 1.5
remote_pid=$(sed -n 's/^# stance-launch: remote pid \([0-9]*\).*/\1/p' "$logs/sim.log" | head -1)
# The host's clock right after the kill (the namespaces share this machine's
# clock; the ssh connection itself takes a good part of a second).
killed_at=$(ip netns exec "$prefix-ctrl" "${SSH[@]}" "kill -9 $remote_pid && date +%s.%N") || it_log "kill over ssh failed"
finish_set
echo "$killed_at" >"$logs/killed_at"
it_log "killed on the host at $killed_at; the launcher saw the sim end at $("$PY" -c 'import json,sys,datetime; s=[x for x in json.load(open(sys.argv[1]))["stages"] if x["name"]=="sim"][0]; print(datetime.datetime.fromisoformat(s["stop_time"]).timestamp())' "$logs/launch.json" 2>/dev/null)"
check "launcher exit 1 (the simulator was killed); sim: killed by signal 9, crashed" \
  'rc == 1 and stage("sim")["signal"] == 9 and stage("sim")["crashed"]'
check "the kill on the host was reported within 1 s (its stop time - the host's time of the kill)" \
  '0 <= (datetime.datetime.fromisoformat(stage("sim")["stop_time"]).timestamp() - float(open(os.path.join(logs, "killed_at")).read())) <= 1.0'
check "the controller stages then stopped cleanly" \
  'all(stage(n)["exit_code"] == 0 for n in ("estimator", "phase1", "phase2", "actuation"))'

# 3. Bad hosts: unreachable, a missing remote program (exit 1, the host named).
write_set "$logs/unreachable.json" root@10.77.0.99 "$BIN"
rc=0; out=$(launch_in_ctrl "$logs/unreachable.json" --logs "$logs/bad1" 2>&1) || rc=$?
printf '%s\n' "$out" >"$logs/unreachable.out"
check "unreachable host: exit 1, naming the host and its address, nothing started" \
  "$rc == 1 and 'host plant (root@10.77.0.99): unreachable by ssh' in open(os.path.join(logs, 'unreachable.out')).read()"
write_set "$logs/noprogram.json" root@10.77.0.1 /nonexistent/bin
rc=0; out=$(launch_in_ctrl "$logs/noprogram.json" --logs "$logs/bad2" 2>&1) || rc=$?
printf '%s\n' "$out" >"$logs/noprogram.out"
check "missing remote program: exit 1, naming it and the host" \
  "$rc == 1 and 'stage sim: /nonexistent/bin/stance-sim is not an executable file on host plant (root@10.77.0.1)' in open(os.path.join(logs, 'noprogram.out')).read()"
it_finish

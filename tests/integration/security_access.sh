#!/usr/bin/env bash
# Access control and the security files (docs/security.md):
# - expired, unsigned, tampered, foreign-CA and mismatched files: every node
#   exits 3 before joining, naming the file (and stance-security check too);
# - a stage started with another stage's identity cannot publish its topic
#   (exit 3, naming the topic and the permissions file);
# - the observer identity may create no writer on a control topic, the driver
#   none on stance/joint_command (exit 3); on a running secured set the
#   observer reads the topics (stance-spy echo) and the driver's motion
#   commands are acknowledged;
# - forged permissions (the observer's, granting stance/joint_command, signed
#   by a permissions CA of its own): every stage refuses them, the forger
#   sees no endpoint and its commands reach nothing.
# The verdict is not asserted: a participant joining a secured lockstep set
# can stall the stages for 10-30 ms (docs/security.md, "Cost, measured").
#   security_access.sh --bin BUILD/bin [--domain OFFSET] [--keep]
source "$(dirname "$0")/lib.sh"
it_init "$@"
[ -x "$BIN/stance-intruder" ] || { it_log "FAIL: $BIN/stance-intruder not built"; exit 1; }
SEC="$REPO/deploy/stance-security"
ok=$logs/sec
"$SEC" init "$ok" >/dev/null || { it_log "FAIL: stance-security init"; exit 1; }
"$SEC" init "$logs/other" >/dev/null
"$SEC" init "$logs/expired" --valid-from 2020-01-01T00:00:00 --valid-until 2020-01-02T00:00:00 >/dev/null

# expect_exit NAME CODE REGEX PROGRAM ARGS...: the program's exit code and a line of its stderr.
expect_exit() {
  local name=$1 code=$2 re=$3
  shift 3
  local rc=0
  timeout 20 "$@" >"$logs/$name.out" 2>"$logs/$name.err" </dev/null || rc=$?
  echo "$rc" >"$logs/$name.rc"
  check "$name: exit $code, /$re/" \
    'int(open(os.path.join(logs, "'$name'.rc")).read()) == '$code' and re.search(r"'"$re"'", open(os.path.join(logs, "'$name'.err")).read())'
}
node() { echo "$BIN/stance-$1" --domain "$DOMAIN"; }

check "stance-security check: the fresh folder is ok" "$("$SEC" check "$ok" >/dev/null 2>&1 && echo True || echo False)"

# --- bad files: each made from a good copy with one thing wrong
bad() { rm -rf "$logs/$1"; cp -r "$ok" "$logs/$1"; }
bad unsigned; cp "$ok/phase1/permissions.xml" "$logs/unsigned/phase1/permissions.p7s"
bad tampered; sed -i 's:<topic>stance/contact_problem</topic>:<topic>stance/*</topic>:' "$logs/tampered/phase1/permissions.p7s"
bad foreign_gov; cp "$logs/other/governance.p7s" "$logs/foreign_gov/governance.p7s"
bad foreign_cert; cp "$logs/other/phase1/cert.pem" "$logs/other/phase1/key.pem" "$logs/foreign_cert/phase1/"
bad mismatched; cp "$ok/actuation/permissions.p7s" "$logs/mismatched/phase1/permissions.p7s"
bad wrong_key; cp "$ok/actuation/key.pem" "$logs/wrong_key/phase1/key.pem"
bad missing; rm "$logs/missing/phase1/key.pem"
expect_exit expired 3 "expired/phase1/cert\.pem: expired on .*2020" $(node phase1) --security "$logs/expired"
expect_exit expired_sim 3 "expired/sim/cert\.pem: expired" $(node sim) --security "$logs/expired" --duration 1
expect_exit unsigned 3 "unsigned/phase1/permissions\.p7s: not signed" $(node phase1) --security "$logs/unsigned"
expect_exit tampered 3 "tampered/phase1/permissions\.p7s: its signature does not verify" $(node phase1) --security "$logs/tampered"
expect_exit foreign_gov 3 "foreign_gov/governance\.p7s: its signature does not verify" $(node phase2) --security "$logs/foreign_gov"
expect_exit foreign_cert 3 "foreign_cert/phase1/cert\.pem: not valid against the identity CA" $(node phase1) --security "$logs/foreign_cert"
expect_exit mismatched 3 "mismatched/phase1/permissions\.p7s: grants 'CN=actuation,O=stance,C=US', but .*phase1/cert\.pem is 'CN=phase1,O=stance,C=US'" $(node phase1) --security "$logs/mismatched"
expect_exit wrong_key 3 "wrong_key/phase1/key\.pem: not the private key of" $(node phase1) --security "$logs/wrong_key"
expect_exit missing 3 "missing/phase1/key\.pem: missing" $(node phase1) --security "$logs/missing"
expect_exit no_folder 3 "--security .*nowhere: no such folder" $(node estimator) --security "$logs/nowhere"
expect_exit no_identity 3 "sec/bob: no such identity .*has: actuation, driver, estimator, observer, phase1, phase2, sim" $(node phase1) --security "$ok" --identity bob
for d in expired unsigned tampered foreign_gov foreign_cert mismatched wrong_key; do
  rc=0; "$SEC" check "$logs/$d" phase1 >/dev/null 2>"$logs/check-$d.err" || rc=$?
  check "stance-security check $d: exit 3 naming a file of $d" \
    "$rc == 3 and '$logs/$d/' in open(os.path.join(logs, 'check-$d.err')).read()"
done

# --- another stage's identity: its permissions do not grant this stage's output
expect_exit phase1_as_estimator 3 "writer on stance/phase1_solution: refused by access control: identity 'estimator' may not publish on stance/phase1_solution \(.*/estimator/permissions\.p7s does not grant it" \
  $(node phase1) --security "$ok" --identity estimator
expect_exit phase2_as_phase1 3 "identity 'phase1' may not publish on stance/phase2_solution" $(node phase2) --security "$ok" --identity phase1
expect_exit actuation_as_phase2 3 "identity 'phase2' may not publish on stance/joint_command" \
  $(node actuation) --security "$ok" --identity phase2
expect_exit estimator_as_sim 3 "identity 'sim' may not (publish on stance/contact_problem|subscribe to stance/motion_command)" \
  $(node estimator) --security "$ok" --identity sim
expect_exit sim_as_actuation 3 "identity 'actuation' may not publish on stance/robot_state" \
  $(node sim) --security "$ok" --identity actuation --duration 1

# --- the observer and the driver: writers their permissions do not grant are
# refused at creation (Fast DDS checks its own permissions; no set needed)
expect_exit observer_writes 3 "identity 'observer' may not publish on stance/joint_command" \
  "$BIN/stance-intruder" --domain "$DOMAIN" --security "$ok" --identity observer --seconds 3
expect_exit driver_writes 3 "identity 'driver' may not publish on stance/joint_command" \
  "$BIN/stance-intruder" --domain "$DOMAIN" --security "$ok" --identity driver --seconds 3
expect_exit observer_drives 3 "identity 'observer' may not publish on stance/motion_command" \
  "$BIN/stance-drive" --domain "$DOMAIN" --security "$ok" --identity observer --gait stand --duration 1

# --- forged permissions: the observer's certificate, with permissions that grant
# it stance/joint_command, signed by a permissions CA of its own (its
# governance too, so its own checks pass). The stages check it from their side.
forged=$logs/forged
rm -rf "$forged"; cp -r "$ok" "$forged"
openssl ecparam -name prime256v1 -genkey -noout -out "$forged/ca/permissions_ca.key"
openssl req -new -x509 -sha256 -days 30 -key "$forged/ca/permissions_ca.key" \
  -subj "/C=US/O=stance/CN=stance permissions CA" -out "$forged/ca/permissions_ca.pem" 2>/dev/null
sed -i 's:</allow_rule>:  <publish><topics><topic>stance/joint_command</topic></topics></publish>\n      </allow_rule>:' \
  "$forged/observer/permissions.xml"
for f in governance observer/permissions; do
  openssl smime -sign -text -in "$forged/$f.xml" -out "$forged/$f.p7s" \
    -signer "$forged/ca/permissions_ca.pem" -inkey "$forged/ca/permissions_ca.key"
done
check "forged: its own check passes, and grants the observer stance/joint_command" \
  "$("$SEC" check "$forged" observer >/dev/null 2>&1 && echo True || echo False) and 'stance/joint_command' in open(os.path.join(logs, 'forged', 'observer', 'permissions.xml')).read().split('<publish>')[1]"

# --- a running secured set: the observer reads, the driver drives, the forgery moves nothing
start_set "$SETS/local-secure.json" --security "$ok" --duration 8
timeout 20 "$BIN/stance-spy" --domain "$DOMAIN" --security "$ok" echo stance/robot_state --count 20 --seconds 10 \
  >"$logs/echo-state.out" 2>"$logs/echo-state.err" || true
timeout 20 "$BIN/stance-spy" --domain "$DOMAIN" --security "$ok" echo stance/joint_command --count 20 --seconds 10 \
  >"$logs/echo-command.out" 2>"$logs/echo-command.err" || true
expect_exit driver_drives 0 "driving on domain" \
  "$BIN/stance-drive" --domain "$DOMAIN" --security "$ok" --gait stand --duration 1
expect_exit forged_writes 0 "trying for 4.0 s" \
  "$BIN/stance-intruder" --domain "$DOMAIN" --security "$forged" --identity observer --seconds 4
alive=$(set_alive)
finish_set
check "the set was running while the observer, the driver and the forger joined" "$alive == 1"
E='[json.loads(l) for l in open(os.path.join(logs, "echo-state.out")) if l.strip()]'
check "observer: stance-spy echo stance/robot_state printed 20 decrypted states" \
  "len($E) == 20 and all(e['topic'] == 'stance/robot_state' and e['sample']['nq'] == 12 for e in $E)"
C='[json.loads(l) for l in open(os.path.join(logs, "echo-command.out")) if l.strip()]'
check "observer: stance-spy echo stance/joint_command printed 20 commands of actuation 10" \
  "len($C) == 20 and all(e['sample']['header']['instance'][4] == 10 for e in $C)"
check "driver: its stop was acknowledged by the estimator" \
  '", acknowledged;" in open(os.path.join(logs, "driver_drives.out")).read()'
F='json.loads([l for l in open(os.path.join(logs, "forged_writes.out")) if l.startswith("{")][-1])'
check "forged: the intruder wrote for 4 s, discovered no endpoint, read no state, matched no reader" \
  "$F['commands_blind'] > 2000 and $F['endpoints_discovered'] == 0 and $F['states_read'] == 0 and $F['command_readers_matched_max'] == 0"
for st in sim estimator phase1 phase2 actuation; do
  check "forged: $st refused the forged permissions (Fast DDS: Failed verification of the permissions file)" \
    '"Error validating remote permissions" in log("'$st'") and "Failed verification of the permissions file" in log("'$st'")'
done
check "the set ran to its end, no missed tick, only actuation's commands, no switch" \
  'rc in (0, 4) and S.get("ticks") == 8000 and S.get("missed_ticks") == 0 and get(S, "instances.actuation") == {"10": 8000} and S.get("instance_switch_count") == 0 and S.get("stale_commands") == 0'
it_finish

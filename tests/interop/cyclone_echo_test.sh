#!/usr/bin/env bash
# cyclone_echo_test.sh ECHO PUBLISHER CYCLONE_XML FASTDDS_XML DOMAIN OUT_DIR
#
# A Cyclone DDS reader (stance-cyclone-echo) receives stance/robot_state from a
# Fast DDS writer (stance-interop-publisher, stance::bus over UDP), both on
# loopback only and on their own DDS domain; then the publisher's `check`
# verifies every sample Cyclone printed against the pattern of its tick.
# Logs and the JSON lines stay in OUT_DIR.
set -u
echo_bin=$1 pub_bin=$2 cyclone_xml=$3 fastdds_xml=$4 domain=$5 out=$6
# Shifted by $STANCE_TEST_DOMAIN_BASE - 40, as tests/integration/lib.sh does.
domain=$(( domain + ${STANCE_TEST_DOMAIN_BASE:-40} - 40 ))
samples=20       # the reader stops after this many
min_samples=10   # the check needs at least this many matching the pattern
reader_timeout=20

# Fast DDS leftovers in /dev/shm (the writer profile may create
# fast_datasharing_* even on UDP): only files no process uses, so DDS tests
# running beside this one keep theirs.
clean_shm() { "$(dirname "$0")/../../deploy/clean-shm.sh"; }
pub_pid=""
cleanup() {
  if [ -n "$pub_pid" ] && kill -0 "$pub_pid" 2>/dev/null; then
    kill -TERM "$pub_pid" 2>/dev/null
    wait "$pub_pid" 2>/dev/null
  fi
  clean_shm
}
trap cleanup EXIT
show_logs() {
  for f in publisher.log echo.log echo.jsonl check.txt; do
    [ -f "$out/$f" ] && { echo "--- $f"; head -c 4000 "$out/$f"; echo; }
  done
}

mkdir -p "$out"
rm -f "$out"/publisher.log "$out"/echo.log "$out"/echo.jsonl "$out"/check.txt
clean_shm
# Only the files given here configure the two sides.
unset FASTRTPS_DEFAULT_PROFILES_FILE FASTDDS_DEFAULT_PROFILES_FILE ROS_DISCOVERY_SERVER
export CYCLONEDDS_URI="file://$cyclone_xml"
start=$(date +%s.%N)

"$pub_bin" publish --domain "$domain" --qos "$fastdds_xml" --transport udp_loopback \
  --period-ms 2 --max-seconds 28 >"$out/publisher.log" 2>&1 &
pub_pid=$!

"$echo_bin" --domain "$domain" --type RobotState --topic stance/robot_state \
  --count "$samples" --timeout "$reader_timeout" >"$out/echo.jsonl" 2>"$out/echo.log"
echo_rc=$?
reader_done=$(date +%s.%N)

kill -TERM "$pub_pid" 2>/dev/null
wait "$pub_pid"
pub_rc=$?
pub_pid=""

"$pub_bin" check "$out/echo.jsonl" --min "$min_samples" >"$out/check.txt" 2>&1
check_rc=$?

printf 'reader: exit %d after %.2f s; publisher: exit %d; check: exit %d\n' \
  "$echo_rc" "$(awk -v a="$start" -v b="$reader_done" 'BEGIN { print b - a }')" "$pub_rc" "$check_rc"
cat "$out/check.txt"
if [ "$echo_rc" -ne 0 ] || [ "$pub_rc" -ne 0 ] || [ "$check_rc" -ne 0 ]; then
  show_logs
  exit 1
fi
head -n 1 "$out/echo.jsonl"

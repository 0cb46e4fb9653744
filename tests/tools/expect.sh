#!/usr/bin/env bash
# expect.sh CODE STDOUT_REGEX STDERR_REGEX -- COMMAND...
# Runs COMMAND; passes when its exit code is CODE and stdout / stderr match the
# extended regular expressions (empty regex: anything).
set -u
code=$1 out_re=$2 err_re=$3
shift 4
out=$(mktemp) err=$(mktemp)
"$@" >"$out" 2>"$err"
rc=$?
ok=1
[ "$rc" -eq "$code" ] || { echo "exit code $rc, expected $code"; ok=0; }
[ -z "$out_re" ] || grep -Eq -- "$out_re" "$out" || { echo "stdout does not match /$out_re/"; ok=0; }
[ -z "$err_re" ] || grep -Eq -- "$err_re" "$err" || { echo "stderr does not match /$err_re/"; ok=0; }
if [ $ok -eq 0 ]; then echo "--- stdout"; head -c 2000 "$out"; echo "--- stderr"; head -c 2000 "$err"; fi
rm -f "$out" "$err"
[ $ok -eq 1 ]

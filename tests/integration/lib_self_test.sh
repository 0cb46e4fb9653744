#!/usr/bin/env bash
# lib.sh itself: a launched test with a failed check exits 1, whether or not
# the script ends with it_finish, and one whose checks all passed exits 0.
# No processes, no DDS: the "node programs" are empty scripts.
set -u
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/stance-lib-self-test.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir "$tmp/bin"
for p in stance-sim stance-estimator stance-phase1 stance-phase2 stance-actuation; do
  printf '#!/bin/sh\n' >"$tmp/bin/$p"
  chmod +x "$tmp/bin/$p"
done
fails=0
# expect RC CHECK-EXPRESSION FINISH(0/1): a script with one check, ended by
# it_finish when FINISH is 1, exits RC.
expect() {
  local want=$1 expr=$2 finish=$3 script="$tmp/case.sh" rc=0 out
  {
    echo "source '$here/lib.sh'"
    echo 'it_init --bin "$1"'
    echo "check 'the case' '$expr'"
    [ "$finish" = 1 ] && echo it_finish
  } >"$script"
  out=$(bash "$script" "$tmp/bin" 2>&1) || rc=$?
  if [ "$rc" -eq "$want" ]; then
    echo "ok    check '$expr', it_finish $finish: exit $rc"
  else
    echo "FAIL  check '$expr', it_finish $finish: exit $rc, expected $want"
    echo "$out" | sed 's/^/      /'
    fails=$((fails + 1))
  fi
}
expect 1 'False' 0
expect 1 'False' 1
expect 0 'True' 0
expect 0 'True' 1
expect 1 'undefined_name' 0  # an expression that raises fails too
[ $fails -eq 0 ]

#!/usr/bin/env bash
# exit_code.sh CODE COMMAND...: passes when COMMAND exits with CODE.
code=$1
shift
"$@"
rc=$?
[ "$rc" -eq "$code" ] || { echo "exit code $rc, expected $code" >&2; exit 1; }

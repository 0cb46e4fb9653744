#!/usr/bin/env bash
# Removes Fast DDS leftovers from /dev/shm (fastrtps_*, sem.fastrtps_*,
# fast_datasharing_*) that no process has mapped or open: a crashed
# participant's files go, those of DDS processes still running (another test,
# another set) stay. `fastdds shm clean` misses some of them after crashes.
#   deploy/clean-shm.sh [--quiet]
# Prints "clean-shm: removed N Fast DDS file(s) from /dev/shm, kept M in use".
set -u
quiet=0
case "${1:-}" in
  --quiet) quiet=1 ;;
  -h | --help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  "") ;;
  *) echo "clean-shm: unknown argument '$1' (try --help)" >&2; exit 2 ;;
esac
shopt -s nullglob
files=(/dev/shm/fastrtps_* /dev/shm/sem.fastrtps_* /dev/shm/fast_datasharing_*)
removed=0 kept=0
if [ ${#files[@]} -gt 0 ]; then
  used=$( { cat /proc/[0-9]*/maps 2>/dev/null | awk '$6 ~ "^/dev/shm/" { print $6 }'
            find /proc/[0-9]*/fd -lname '/dev/shm/*' -printf '%l\n' 2>/dev/null; } | sort -u)
  for f in "${files[@]}"; do
    if grep -qxF -- "$f" <<<"$used"; then
      kept=$((kept + 1))
    elif rm -f -- "$f"; then
      removed=$((removed + 1))
    fi
  done
fi
[ "$quiet" = 1 ] || echo "clean-shm: removed $removed Fast DDS file(s) from /dev/shm, kept $kept in use"
exit 0

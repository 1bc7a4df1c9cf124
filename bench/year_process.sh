#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A stored year reprocessed, as after a change of method or mission dictionary:
# `staracc process --reprocess` runs every complete orbit's job again on --workers
# threads, timed whole process with its peak RSS (issue 10: under 30 s on two cores,
# memory flat).
#
#   cmake --workflow --preset release && bench/year_db.sh && bench/year_process.sh [DB] [WORKERS...]
#
# DB defaults to build/bench/year.db; WORKERS to "2 1". The jobs' results are
# rewritten with the same figures.
set -euo pipefail
cd "$(dirname "$0")/.."
db=${1:-build/bench/year.db}
shift || true
workers=("$@")
[ ${#workers[@]} -gt 0 ] || workers=(2 1)
staracc=${STARACC:-./build/staracc}
[ -f "$db" ] || { echo "year_process: no $db; build it with bench/year_db.sh" >&2; exit 1; }
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for n in "${workers[@]}"; do
  /usr/bin/time -f '%e %M' -o "$log" "$staracc" process --db "$db" --reprocess --workers "$n" > /dev/null
  read -r wall rss < "$log"
  jobs=$(sqlite3 "$db" "SELECT count(*) FROM job WHERE state = 'done'")
  printf 'year_process: %s jobs, --workers %s: %s s, peak RSS %.1f MB\n' "$jobs" "$n" "$wall" "$(awk -v k="$rss" 'BEGIN { print k / 1024 }')"
done

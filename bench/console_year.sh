#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The console and the series endpoint on a stored year (issue 11): the overview drawn
# in under 1 s, an orbit page in under 500 ms, and the series endpoint answering one
# orbit in under 50 ms, with 5 500 orbits in the store. Loopback only.
#
#   cmake --workflow --preset release && bench/year_db.sh && bench/console_year.sh [DB]
set -euo pipefail
cd "$(dirname "$0")/.."
db=${1:-build/bench/year.db}
staracc=${STARACC:-./build/staracc}  # STARACC: another build's binary
build=$(dirname "$staracc")
port=18490
[ -f "$db" ] || { echo "console_year: no $db; run bench/year_db.sh first" >&2; exit 1; }
work=$(mktemp -d)
"$staracc" serve --db "$db" --listen 127.0.0.1:$port --settle 3600 2> "$work/serve.log" &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null; rm -rf "$work"' EXIT
for _ in $(seq 100); do curl -sf 127.0.0.1:$port/healthz >/dev/null && break; sleep 0.1; done
orbits=$(curl -s "127.0.0.1:$port/api/v1/orbits/latest" | python3 -c "import json,sys; print(json.load(sys.stdin)['orbit']['number'])")
echo "console_year: $orbits orbits, $(du -h "$db" | cut -f1) of database"

# The series endpoint: 20 orbits spread over the year, each kind of an orbit page
# alone and all of them in one request (as the page asks); the median and the
# slowest of the 20.
series() {
  local query=$1 times=()
  for i in $(seq 20); do
    n=$(( (i * orbits) / 21 ))
    times+=("$(curl -s -o /dev/null -w '%{time_total}' "127.0.0.1:$port/api/v1/orbits/$n/series?$query")")
  done
  printf '%s\n' "${times[@]}" | sort -n | awk -v q="$query" '{t[NR] = $1 * 1000} END {printf "series %-60s median %6.1f ms, slowest %6.1f ms\n", q, t[int((NR + 1) / 2)], t[NR]}'
}
for kind in attitude nea residuals stars temperatures angle relative; do series "kind=$kind&max_points=3000"; done
series "kind=attitude,nea,stars,residuals,temperatures,angle,relative&max_points=3000"

NODE_PATH=$build/web/node_modules node web/test/console_timing.cjs "http://127.0.0.1:$port" 5

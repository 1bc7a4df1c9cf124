#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Builds a database holding a year of simulated PuJiang-1 downlink (about 5 500 orbits)
# with every orbit's job run, for the daemon's benchmarks (bench/serve_bench.sh).
#
#   cmake --workflow --preset release && bench/year_db.sh [DB] [DAYS]
set -euo pipefail
cd "$(dirname "$0")/.."
db=${1:-build/bench/year.db}
days=${2:-365}
staracc=${STARACC:-./build/staracc}  # STARACC: another build's binary
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$(dirname "$db")"
orbits_total=$(python3 -c "print(int($days * 86400 / 5700) + 1)")
part=400   # orbits per simulated archive
start=1735689600  # 2025-01-01: a year of data ends before today
done_orbits=0
while [ "$done_orbits" -lt "$orbits_total" ]; do
  n=$(( orbits_total - done_orbits < part ? orbits_total - done_orbits : part ))
  t=$(( start + done_orbits * 5700 ))
  "$staracc" simulate --orbits "$n" --seed $((done_orbits + 1)) --start "$t" --out "$work/part.cadu" 2>/dev/null
  "$staracc" ingest --db "$db" "$work/part.cadu" > /dev/null 2>&1
  done_orbits=$(( done_orbits + n ))
  echo "year_db: $done_orbits / $orbits_total orbits ingested" >&2
done
"$staracc" process --db "$db" > /dev/null
echo "year_db: $(du -h "$db" | cut -f1) in $db" >&2

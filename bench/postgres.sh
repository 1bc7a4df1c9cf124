#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The PostgreSQL store against SQLite's, on the same machine, one after the other
# (issue 15): ingest samples/s into each and a psql \copy of the same rows, and orbit
# jobs/s with 1, 2 and 4 staracc worker processes against process on SQLite. A
# throwaway cluster (tests/support/postgres_cluster.sh, fsync on) is started and
# stopped.
#
#   cmake --workflow --preset release && bench/postgres.sh [ORBITS]
#
# ORBITS defaults to 400 (26 days).
set -euo pipefail
cd "$(dirname "$0")/.."
orbits=${1:-400}
staracc=${STARACC:-./build/staracc}
work=$(mktemp -d /tmp/staracc-pgbench.XXXXXX)
cluster=$work/cluster
trap 'tests/support/postgres_cluster.sh stop "$cluster" > /dev/null; rm -rf "$work"' EXIT
STARACC_PG_FSYNC=on tests/support/postgres_cluster.sh start "$cluster" > /dev/null
socket=$(cat "$cluster/socket")
admin="postgresql:///postgres?host=$socket&user=staracc"
uri() { echo "postgresql:///$1?host=$socket&user=staracc"; }
psql -qX "$admin" -c "CREATE DATABASE bench" -c "CREATE DATABASE bench_copy"
seconds() { /usr/bin/time -f %e -o "$work/t" "$@" > /dev/null 2>&1; cat "$work/t"; }

echo "postgres bench: simulating $orbits orbits"
"$staracc" simulate --out "$work/a.cadu" --orbits "$orbits" --seed 15 > /dev/null
t_sqlite=$(seconds "$staracc" ingest --db "$work/a.db" "$work/a.cadu")
t_pg=$(seconds "$staracc" ingest --db "$(uri bench)" "$work/a.cadu")
samples=$(sqlite3 "$work/a.db" "SELECT (SELECT sum(n) FROM attitude_block) + (SELECT sum(n) FROM aux_block)
  + (SELECT count(*) FROM orbit_angle_sample) + (SELECT count(*) FROM dual_sample)")
# The same rows again, by psql's \copy of what the ingest stored (blocks included)
# into an empty store: the bulk load's ceiling on this machine.
"$staracc" process --db "$(uri bench_copy)" --workers 0 > /dev/null
tables="unit ingest_source attitude_block aux_block orbit_angle_sample dual_sample"
for t in $tables; do psql -qX "$(uri bench)" -c "\\copy $t TO '$work/$t.copy'"; done
start=$(date +%s.%N)
for t in $tables; do psql -qX "$(uri bench_copy)" -c "\\copy $t FROM '$work/$t.copy'"; done
t_copy=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
rate() { awk -v n="$samples" -v t="$1" 'BEGIN { printf "%.0f", n / t }'; }
printf 'postgres bench: ingest of %s samples: SQLite %s s (%s/s), PostgreSQL %s s (%s/s), psql \\copy of the stored rows %.2f s (%s/s)\n' \
  "$samples" "$t_sqlite" "$(rate "$t_sqlite")" "$t_pg" "$(rate "$t_pg")" "$t_copy" "$(rate "$t_copy")"

# Jobs: every orbit's job run again, on SQLite by process, on PostgreSQL by worker
# processes (one thread each).
"$staracc" process --db "$work/a.db" > /dev/null
jobs=$(sqlite3 "$work/a.db" "SELECT count(*) FROM job WHERE state = 'done'")
for n in 1 2; do
  t=$(seconds "$staracc" process --db "$work/a.db" --reprocess --workers "$n")
  printf 'postgres bench: %s jobs on SQLite, process --workers %s: %s s (%s jobs/s)\n' "$jobs" "$n" "$t" \
    "$(awk -v n="$jobs" -v t="$t" 'BEGIN { printf "%.0f", n / t }')"
done
for n in 1 2 4; do
  "$staracc" process --db "$(uri bench)" --reprocess --workers 0 > /dev/null
  start=$(date +%s.%N)
  for i in $(seq "$n"); do "$staracc" worker --db "$(uri bench)" --once > /dev/null 2>&1 & done
  wait
  t=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  done_jobs=$(psql -qXAt "$(uri bench)" -c "SELECT count(*) FROM job WHERE state = 'done'")
  printf 'postgres bench: %s jobs on PostgreSQL, %s worker process(es): %.2f s (%s jobs/s)\n' "$done_jobs" "$n" "$t" \
    "$(awk -v n="$done_jobs" -v t="$t" 'BEGIN { printf "%.0f", n / t }')"
done

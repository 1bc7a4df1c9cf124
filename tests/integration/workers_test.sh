#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Job workers as separate processes on one PostgreSQL store (issue 15), against the
# throwaway cluster of the ctest fixture (STARACC_TEST_POSTGRES):
#   1. three ingests at once of overlapping archives store every sample once: the
#      counts of one SQLite ingest of the whole archive; and so does an ingest
#      SIGKILLed at random moments eight times, then let finish;
#   2. two, then four, worker processes run every orbit's job of a simulated month
#      (455 orbits) exactly once;
#   3. a worker SIGKILLed mid-job loses its lease, and another finishes the job;
#   4. the results are those of staracc process on SQLite, figure for figure.
#
#   workers_test.sh STARACC [ORBITS]
set -euo pipefail

staracc=${1:?usage: workers_test.sh STARACC [ORBITS]}
orbits=${2:-455}  # a month of 95 min orbits
cluster=${STARACC_TEST_POSTGRES:?run under ctest (the postgres fixture), or set it}
socket=$(cat "$cluster/socket")
work=$(mktemp -d /tmp/staracc-workers.XXXXXX)
trap 'pkill -KILL -f "worker --db postgresql:///workers_" 2> /dev/null || true; rm -rf "$work"' EXIT

database=workers_$$
admin="postgresql:///postgres?host=$socket&user=staracc"
uri="postgresql:///$database?host=$socket&user=staracc"
psql -qX "$admin" -c "DROP DATABASE IF EXISTS $database" -c "CREATE DATABASE $database"
q() { psql -qXAt "$uri" -c "$1"; }
# The samples of every kind a store at URI $1 holds: attitude|aux|orbit angles|dual.
sample_counts() {
  psql -qXAt "$1" -c "SELECT (SELECT sum(n) FROM attitude_block) || '|' ||
    (SELECT sum(n) FROM aux_block) || '|' || (SELECT count(*) FROM orbit_angle_sample) || '|' ||
    (SELECT count(*) FROM dual_sample)"
}
fail() { echo "workers_test: FAILED: $*" >&2; exit 1; }

echo "workers_test: simulating $orbits orbits"
"$staracc" simulate --out "$work/all.cadu" --orbits "$orbits" --seed 15 > /dev/null
# Overlapping passes: the whole archive under a second name (another station), and
# its first 60 % (a pass cut short), ingested at once with the whole.
cp "$work/all.cadu" "$work/station2.cadu"
head -c $(($(stat -c %s "$work/all.cadu") * 6 / 10)) "$work/all.cadu" > "$work/short.cadu"

"$staracc" ingest --db "$work/one.db" "$work/all.cadu" > /dev/null
for f in all station2 short; do
  "$staracc" ingest --db "$uri" "$work/$f.cadu" > "$work/ingest-$f.json" &
done
wait
want=$(sqlite3 "$work/one.db" "SELECT (SELECT sum(n) FROM attitude_block), (SELECT sum(n) FROM aux_block),
  (SELECT count(*) FROM orbit_angle_sample), (SELECT count(*) FROM dual_sample)")
got=$(sample_counts "$uri")
[ "$want" = "$got" ] || fail "three ingests at once stored $got samples, one ingest $want"
echo "workers_test: 3 overlapping ingests at once stored each sample once ($got)"

# An ingest SIGKILLed at random moments, eight times, then let finish: every batch
# is whole or absent, so the store ends with what one clean ingest stores, and the
# file's source complete.
killed_db=${database}_killed
psql -qX "$admin" -c "DROP DATABASE IF EXISTS $killed_db" -c "CREATE DATABASE $killed_db"
killed_uri="postgresql:///$killed_db?host=$socket&user=staracc"
RANDOM=15
for _ in $(seq 8); do
  "$staracc" ingest --db "$killed_uri" "$work/all.cadu" > /dev/null 2>&1 &
  pid=$!
  sleep "$((RANDOM % 4)).$((RANDOM % 10))"
  kill -KILL "$pid" 2> /dev/null || true
  wait "$pid" 2> /dev/null || true
done
"$staracc" ingest --db "$killed_uri" "$work/all.cadu" > /dev/null || fail "the ingest after the kills failed"
got_killed=$(sample_counts "$killed_uri")
[ "$got_killed" = "$want" ] || fail "an ingest killed 8 times stored $got_killed samples, one ingest $want"
[ "$(psql -qXAt "$killed_uri" -c "SELECT state FROM ingest_source")" = complete ] ||
  fail "the killed ingest's source is not complete"
psql -qX "$admin" -c "DROP DATABASE $killed_db"
echo "workers_test: an ingest SIGKILLed 8 times at random moments, then finished, stored each sample once"

# Runs `n` workers at once until the queue is empty; every job must then be done,
# each run exactly `runs` times, and the workers' logs must name each job once.
run_workers() {
  local n=$1 runs=$2
  "$staracc" process --db "$uri" --reprocess --workers 0 > /dev/null
  for i in $(seq "$n"); do
    "$staracc" worker --db "$uri" --once --lease 2 > "$work/worker-$n-$i.log" 2>&1 &
  done
  wait
  local jobs done_lines
  jobs=$(q "SELECT count(*) FROM job")
  [ "$(q "SELECT count(*) FROM job WHERE state = 'done' AND runs = $runs")" = "$jobs" ] ||
    fail "$n workers: $(q "SELECT state || ' ' || runs || ': ' || count(*) FROM job GROUP BY 1")"
  done_lines=$(cat "$work"/worker-"$n"-*.log | grep -c "done in")
  [ "$done_lines" = "$jobs" ] || fail "$n workers ran $done_lines jobs for $jobs orbits"
  echo "workers_test: $n workers ran each of $jobs jobs once ($(for i in $(seq "$n"); do
    grep -c "done in" "$work/worker-$n-$i.log"; done | paste -sd+))"
}
run_workers 2 1
run_workers 4 2

# A worker killed while it holds a job: kill it until one dies mid-job (its jobs
# take milliseconds, so most moments are mid-job), then its job waits out the lease.
"$staracc" process --db "$uri" --reprocess --workers 0 > /dev/null
for attempt in 1 2 3 4 5; do
  "$staracc" worker --db "$uri" --lease 5 > "$work/killed.log" 2>&1 &
  pid=$!
  until grep -q "done in" "$work/killed.log"; do sleep 0.01; done
  kill -KILL "$pid"
  wait "$pid" 2> /dev/null || true
  held=$(q "SELECT orbit_id || ' ' || runs FROM job WHERE state = 'running'")
  [ -n "$held" ] && break
  "$staracc" process --db "$uri" --workers 0 > /dev/null
done
[ -n "$held" ] || fail "no kill landed mid-job in 5 attempts"
read -r orbit runs <<< "$held"
echo "workers_test: killed a worker holding orbit $orbit's job (run $runs)"
"$staracc" worker --db "$uri" --once --lease 2 > "$work/survivor.log" 2>&1
# Unless its 5 s lease ran out meanwhile (a slow machine), the killed job is still
# its dead worker's: the survivor left it.
if [ "$(q "SELECT lease_until > extract(epoch FROM now()) FROM job WHERE orbit_id = $orbit")" = t ]; then
  [ "$(q "SELECT state FROM job WHERE orbit_id = $orbit")" = running ] ||
    fail "the killed worker's job was taken before its lease ran out"
fi
until [ "$(q "SELECT coalesce(lease_until < extract(epoch FROM now()), true) FROM job
              WHERE orbit_id = $orbit")" = t ]; do sleep 0.2; done
"$staracc" worker --db "$uri" --once --lease 2 > "$work/survivor2.log" 2>&1
[ "$(q "SELECT state || ' ' || runs FROM job WHERE orbit_id = $orbit")" = "done $((runs + 1))" ] ||
  fail "orbit $orbit after its lease ran out: $(q "SELECT state, runs FROM job WHERE orbit_id = $orbit")"
[ "$(q "SELECT count(*) FROM job WHERE state != 'done'")" = 0 ] || fail "jobs left undone"
echo "workers_test: another worker finished it once its lease ran out"

# The same figures as SQLite's.
"$staracc" process --db "$work/one.db" --json > "$work/sqlite.json"
"$staracc" process --db "$uri" --json > "$work/postgres.json"
cmp -s "$work/sqlite.json" "$work/postgres.json" || fail "PostgreSQL's results differ from SQLite's"
echo "workers_test: every orbit's result is SQLite's, byte for byte"
# staracc migrate: the SQLite store copied into a new database, its counts verified,
# answers the same.
psql -qX "$admin" -c "CREATE DATABASE ${database}_copy"
copy="postgresql:///${database}_copy?host=$socket&user=staracc"
"$staracc" migrate --from "$work/one.db" --to "$copy" > "$work/migrate.txt" 2> /dev/null ||
  fail "migrate: $(cat "$work/migrate.txt")"
grep -q "the copy is whole" "$work/migrate.txt" || fail "migrate did not verify its counts"
"$staracc" process --db "$copy" --json > "$work/copy.json"
cmp -s "$work/sqlite.json" "$work/copy.json" || fail "the migrated store's results differ"
"$staracc" migrate --from "$work/one.db" --to "$copy" > /dev/null 2>&1 &&
  fail "migrate into a store with rows succeeded"
echo "workers_test: staracc migrate copied the SQLite store whole, with the same results"
psql -qX "$admin" -c "DROP DATABASE $database" -c "DROP DATABASE ${database}_copy"
echo "workers_test: passed"

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The daemon's API on a real streaming replica (issue 15, docs/operations.md "Past one
# machine"): a primary and a hot standby made by pg_basebackup -R, as the docs say,
# then `serve --db PRIMARY --read-db REPLICA`:
#   1. the replica is one: it follows the primary and refuses writes;
#   2. the API reads what the primary holds, through the replica (orbits, jobs, alerts,
#      and another mission's with mission=);
#   3. an operator's acknowledgement is written to the primary and answered from there;
#      the API's reads do not see it while the replica's replay is paused, and do once
#      it goes on;
#   4. the replica promoted, the daemon pointed at it goes on with every result.
#
#   replica_test.sh STARACC
set -euo pipefail

staracc=${1:?usage: replica_test.sh STARACC}
here=$(cd "$(dirname "$0")" && pwd)
cluster_sh=$here/../support/postgres_cluster.sh
work=$(mktemp -d /tmp/staracc-replica.XXXXXX)
chmod 755 "$work"
daemon=
cleanup() {
  [ -z "$daemon" ] || kill -KILL "$daemon" 2> /dev/null || true
  "$cluster_sh" stop "$work/replica" > /dev/null 2>&1 || true
  "$cluster_sh" stop "$work/primary" > /dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "replica_test: FAILED: $*" >&2
  [ ! -f "$work/serve.log" ] || tail -20 "$work/serve.log" >&2
  exit 1
}

"$cluster_sh" start "$work/primary" > /dev/null
primary_socket=$(cat "$work/primary/socket")
psql -qX "postgresql:///postgres?host=$primary_socket&user=staracc" -c "CREATE DATABASE staracc"
primary="postgresql:///staracc?host=$primary_socket&user=staracc"

# Two satellites in the primary, with their jobs run: PuJiang-1's CCD noisy enough to
# open alerts, and PuJiang-2.
start=$(($(date +%s) - 8 * 3600))
"$staracc" simulate --orbits 3.2 --noise CCD=2@2 --start "$start" --out "$work/pj1.cadu" > /dev/null 2>&1
"$staracc" simulate --orbits 2.2 --seed 9 --start "$start" --out "$work/pj2.cadu" > /dev/null 2>&1
sed 's/"mission": "PuJiang-1"/"mission": "PuJiang-2"/' "$here/../../schema/missions/pujiang1.json" \
  > "$work/pujiang2.json"
"$staracc" ingest --db "$primary" "$work/pj1.cadu" > /dev/null
"$staracc" ingest --db "$primary" --mission "$work/pujiang2.json" "$work/pj2.cadu" > /dev/null
"$staracc" process --db "$primary" --settle 0 > /dev/null
"$staracc" process --db "$primary" --mission "$work/pujiang2.json" --settle 0 > /dev/null

"$cluster_sh" replica "$work/primary" "$work/replica" > /dev/null
replica="postgresql:///staracc?host=$(cat "$work/replica/socket")&user=staracc"
q() { psql -qXAt "$1" -c "$2"; }
[ "$(q "$replica" "SELECT pg_is_in_recovery()")" = t ] || fail "the replica is not a standby"
if q "$replica" "CREATE TABLE written_on_a_replica (x int)" > /dev/null 2>&1; then
  fail "the replica took a write"
fi
echo "replica_test: the replica is a hot standby and refuses writes"

# The daemon: its writes to the primary, the API's reads from the replica.
cat > "$work/tokens.json" << 'EOF'
{"tokens": [{"name": "ops-anna", "role": "operate", "token": "anna-0123456789abcdef"}]}
EOF
chmod 600 "$work/tokens.json"
echo "{\"tokens_file\": \"$work/tokens.json\"}" > "$work/c.json"
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
api=http://127.0.0.1:$port
"$staracc" serve --config "$work/c.json" --db "$primary" --read-db "$replica" --workers 0 \
  --listen "127.0.0.1:$port" --raw-dir "$work/raw" --create-dirs > "$work/serve.log" 2>&1 &
daemon=$!
for _ in $(seq 100); do curl -sf "$api/healthz" > /dev/null && break; sleep 0.1; done
curl -sf "$api/healthz" > /dev/null || fail "the daemon did not start"

count() { python3 -c "import json,sys; print(len(json.load(sys.stdin)['$1']))"; }
orbits=$(curl -sf "$api/api/v1/orbits" | count orbits)
[ "$orbits" = "$(q "$primary" "SELECT count(*) FROM orbit o JOIN mission m ON m.id = o.mission_id
                              WHERE m.name = 'PuJiang-1'")" ] ||
  fail "the API read $orbits orbits"
done_jobs=$(curl -sf "$api/api/v1/jobs?state=done" | count jobs)
[ "$done_jobs" -ge 3 ] || fail "the API read $done_jobs done jobs"
theirs=$(curl -sf "$api/api/v1/orbits?mission=PuJiang-2" | count orbits)
[ "$theirs" -ge 2 ] || fail "the API read $theirs orbits of PuJiang-2"
# staracc process runs the jobs without the alert rules: the daemon evaluates them as
# it starts, on the primary, and the replica has the alerts a moment later.
first_open() {
  curl -sf "$api/api/v1/alerts?state=open" |
    python3 -c "import json,sys; a=json.load(sys.stdin)['alerts']; print(a[0]['id'] if a else '')"
}
alert=
for _ in $(seq 600); do
  alert=$(first_open)
  [ -z "$alert" ] || break
  sleep 0.1
done
[ -n "$alert" ] || fail "no alert opened within 60 s"
echo "replica_test: the API reads the primary's data through the replica" \
  "($orbits orbits, $done_jobs done jobs, $theirs orbits of PuJiang-2, alert $alert open)"

# The acknowledgement goes to the primary and its answer comes from there at once,
# while the API's reads come from the replica: with its replay paused they do not
# see it, and once replay goes on they do.
q "$replica" "SELECT pg_wal_replay_pause()" > /dev/null
acked=$(curl -sf -X POST -H "Authorization: Bearer anna-0123456789abcdef" \
  -d '{"comment": "seen on the replica test"}' "$api/api/v1/alerts/$alert/ack" |
  python3 -c "import json,sys; print(json.load(sys.stdin)['alert']['ack']['by'])")
[ "$acked" = ops-anna ] || fail "the acknowledgement answered $acked"
[ "$(q "$primary" "SELECT acked_by FROM alert WHERE id = $alert")" = ops-anna ] ||
  fail "the acknowledgement is not on the primary"
acked_by() {
  curl -sf "$api/api/v1/alerts/$alert" |
    python3 -c "import json,sys; print((json.load(sys.stdin)['alert'].get('ack') or {}).get('by'))"
}
[ "$(acked_by)" = None ] || fail "the API read the acknowledgement from the primary, not the replica"
q "$replica" "SELECT pg_wal_replay_resume()" > /dev/null
for _ in $(seq 100); do
  [ "$(acked_by)" = ops-anna ] && break
  sleep 0.1
done
[ "$(acked_by)" = ops-anna ] || fail "the replica's API shows the acknowledgement by $(acked_by)"
echo "replica_test: an acknowledgement went to the primary, and the API read it" \
  "from the replica once its replay went on"
kill -TERM "$daemon"
wait "$daemon" || fail "the daemon stopped with an error"
daemon=

# The primary lost: the replica promoted, the daemon pointed at it has everything.
before=$(q "$primary" "SELECT count(*) FROM job WHERE state = 'done'")
"$cluster_sh" stop "$work/primary" > /dev/null
bin=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -1)
as_server=()
[ "$(id -u)" -ne 0 ] || as_server=(runuser -u staracc-pg --)
"${as_server[@]}" "$bin/pg_ctl" -D "$(cat "$work/replica/cluster")/data" -w promote > /dev/null
[ "$(q "$replica" "SELECT pg_is_in_recovery()")" = f ] || fail "the replica was not promoted"
after=$(q "$replica" "SELECT count(*) FROM job WHERE state = 'done'")
[ "$after" = "$before" ] || fail "the promoted replica has $after done jobs, the primary had $before"
"$staracc" ingest --db "$replica" "$work/pj1.cadu" > "$work/again.json" ||
  fail "the promoted replica refused an ingest"
grep -q '"duplicates"' "$work/again.json" || fail "the ingest into the promoted replica said nothing"
echo "replica_test: promoted, the replica holds all $after done jobs and takes an ingest"
echo "replica_test: passed"

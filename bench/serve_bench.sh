#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The daemon under load on loopback (issue 4): GET /api/v1/orbits/{n} with a year of
# orbits stored (target 20 000 requests/s, p99 under 10 ms), a live TCP feed of a
# simulated day while the API is under load (target 100x real time), and the daemon's
# RSS with a year of data (target under 100 MB). Traffic goes to 127.0.0.1 only, for a
# bounded time.
#
#   cmake --workflow --preset release && bench/year_db.sh && bench/serve_bench.sh [DB]
set -euo pipefail
cd "$(dirname "$0")/.."
db=${1:-build/bench/year.db}
staracc=./build/staracc
work=$(mktemp -d)
http_port=18480
tcp_port=18481
[ -f "$db" ] || { echo "serve_bench: no $db; run bench/year_db.sh first" >&2; exit 1; }
command -v wrk >/dev/null || { echo "serve_bench: wrk missing; run deploy/install-deps.sh" >&2; exit 1; }

# The daemon runs on the benchmark database itself (copying gigabytes would take
# longer than the benchmark); the live day it ingests is stored once however often
# the benchmark runs.
"$staracc" serve --db "$db" --listen 127.0.0.1:$http_port --tcp-listen 127.0.0.1:$tcp_port \
  --settle 3600 2> "$work/serve.log" &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null; rm -rf "$work"' EXIT
for _ in $(seq 100); do curl -sf 127.0.0.1:$http_port/healthz >/dev/null && break; sleep 0.1; done
orbits=$(sqlite3 "$db" "SELECT count(*) FROM job WHERE state = 'done'")
echo "serve_bench: $orbits orbits with results in $(du -h "$db" | cut -f1) of database"

cat > "$work/orbits.lua" <<LUA
math.randomseed(42)
request = function()
  return wrk.format("GET", "/api/v1/orbits/" .. math.random(1, $orbits))
end
LUA
echo "== GET /api/v1/orbits/{random n}, 2 threads, 32 connections, 15 s"
wrk -t2 -c32 -d15s --latency -s "$work/orbits.lua" http://127.0.0.1:$http_port/ | grep -E "Requests/sec|Latency|50%|90%|99%|requests in"
echo "daemon RSS after the load: $(ps -o rss= -p $pid | awk '{printf "%.1f MB", $1/1024}')"

echo "== a live TCP feed of one simulated day while the API is under load"
"$staracc" simulate --orbits 15 --seed 99 --start 2026-06-01T00:00:00Z --out "$work/day.cadu" 2>/dev/null
bytes=$(stat -c %s "$work/day.cadu")
wrk -t1 -c16 -d30s -s "$work/orbits.lua" http://127.0.0.1:$http_port/ > "$work/wrk2.txt" &
wrk_pid=$!
sleep 1
start=$(date +%s.%N)
python3 - "$work/day.cadu" $tcp_port <<'PY'
import socket, sys
data = open(sys.argv[1], "rb").read()
s = socket.create_connection(("127.0.0.1", int(sys.argv[2])))
s.sendall(data)
s.close()
PY
# Done when the link has counted every byte and committed (its counters are reported
# at each one-second commit).
link_bytes() {
  curl -s 127.0.0.1:$http_port/api/v1/links | python3 -c "import json,sys; print(sum(l['counters'].get('bytes',0) for l in json.load(sys.stdin)['links'] if l['kind']=='tcp-server'))"
}
while [ "$(link_bytes)" -lt "$bytes" ]; do sleep 0.05; done
end=$(date +%s.%N)
wait $wrk_pid || true
python3 -c "e=$end-$start; print(f'{$bytes/1e6:.1f} MB (86 400 s of downlink) ingested in {e:.2f} s: {86400/e:.0f}x real time, at most 1 s of it the commit interval')"
grep -E "Requests/sec" "$work/wrk2.txt" | sed 's/^/API meanwhile: /'
echo "daemon RSS at the end: $(ps -o rss= -p $pid | awk '{printf "%.1f MB", $1/1024}')"

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Four TCP stations, one UDP stream and the drop directory feeding the daemon at once,
# each at 100x real time, while wrk loads the API (issue 12). Reports whether every
# sample was stored (against a clean `staracc ingest` of the same files), the API's
# latency under that load and the daemon's peak RSS. Loopback only, bounded in time.
#
#   cmake --workflow --preset release && bench/feeds_load.sh [ORBITS_EACH]   (default 1)
#
# Exits 1 when a sample is missing, the API's p99 is 10 ms or more, or the daemon's
# peak RSS is 100 MB or more (CI runs it with 0.3 orbits each).
set -euo pipefail
cd "$(dirname "$0")/.."
orbits=${1:-1}
staracc=./build/staracc
work=$(mktemp -d)
http_port=18580; tcp_port=18581; udp_port=18582
command -v wrk >/dev/null || { echo "feeds_load: wrk missing; run deploy/install-deps.sh" >&2; exit 1; }

# Six passes, a day apart, so that every sample is its own.
for i in 1 2 3 4 5 6; do
  "$staracc" simulate --orbits "$orbits" --seed $i --start "2026-01-0${i}T00:00:00Z" --out "$work/p$i.cadu" 2>/dev/null
done
"$staracc" ingest --db "$work/clean.db" "$work"/p*.cadu > /dev/null 2>&1
want=$(sqlite3 "$work/clean.db" "SELECT coalesce(sum(n), 0) FROM attitude_block")

mkdir -p "$work/drop"
"$staracc" serve --db "$work/s.db" --listen 127.0.0.1:$http_port --tcp-listen 127.0.0.1:$tcp_port \
  --udp-listen 127.0.0.1:$udp_port --drop-dir "$work/drop" --create-dirs --drop-settle 1 --settle 5 2> "$work/serve.log" &
pid=$!
trap 'kill $pid 2>/dev/null; wait $pid 2>/dev/null; rm -rf "$work"' EXIT
for _ in $(seq 100); do curl -sf 127.0.0.1:$http_port/healthz >/dev/null && break; sleep 0.1; done

# A pass lasts 5700 s an orbit on board; at 100x real time, 57 s an orbit here.
seconds=$(python3 -c "print(round(5700 * $orbits / 100))")
echo "feeds_load: 4 TCP stations, 1 UDP stream, 1 dropped file; $orbits orbit(s) each at 100x real time ($seconds s)"
cat > "$work/paced.py" <<'PY'
import socket, sys, threading, time
files, tcp, udp, seconds = sys.argv[1:6], int(sys.argv[6]), int(sys.argv[7]), float(sys.argv[8])
def paced(data, send, chunk):
    start = time.monotonic()
    for i in range(0, len(data), chunk):
        due = start + seconds * i / len(data)
        delay = due - time.monotonic()
        if delay > 0: time.sleep(delay)
        send(data[i:i + chunk])
def station(path):
    s = socket.create_connection(("127.0.0.1", tcp))
    paced(open(path, "rb").read(), s.sendall, 8192)
    s.close()
def datagrams(path):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    paced(open(path, "rb").read(), lambda b: s.sendto(b, ("127.0.0.1", udp)), 1028 * 4)
threads = [threading.Thread(target=station, args=(f,)) for f in files[:4]]
threads.append(threading.Thread(target=datagrams, args=(files[4],)))
for t in threads: t.start()
for t in threads: t.join()
PY
python3 "$work/paced.py" "$work"/p1.cadu "$work"/p2.cadu "$work"/p3.cadu "$work"/p4.cadu "$work"/p5.cadu \
  $tcp_port $udp_port "$seconds" &
feeds=$!
cp "$work/p6.cadu" "$work/drop/p6.cadu"

cat > "$work/api.lua" <<'LUA'
local paths = {"/healthz", "/api/v1/orbits?limit=20", "/api/v1/links", "/api/v1/alerts?state=open", "/metrics"}
local i = 0
request = function()
  i = i % #paths + 1
  return wrk.format("GET", paths[i])
end
LUA
peak=0
( while kill -0 $feeds 2>/dev/null; do ps -o rss= -p $pid; sleep 1; done ) > "$work/rss.txt" &
wrk -t1 -c8 -d"${seconds}s" --latency -s "$work/api.lua" http://127.0.0.1:$http_port/ > "$work/wrk.txt"
wait $feeds
sleep 3  # the last one-second commits
got=$(curl -s 127.0.0.1:$http_port/api/v1/units | python3 -c "import json,sys; print(sum(u['samples'] for u in json.load(sys.stdin)['units']))")
peak=$(sort -n "$work/rss.txt" | tail -1 | awk '{printf "%.1f", $1/1024}')
grep -E "Requests/sec|Latency |50%|99%" "$work/wrk.txt"
p99_ms=$(awk '$1 == "99%" { v = $2; if (v ~ /us$/) { sub(/us$/, "", v); v /= 1000 } else if (v ~ /ms$/) { sub(/ms$/, "", v) } else if (v ~ /s$/) { sub(/s$/, "", v); v *= 1000 } print v }' "$work/wrk.txt")
failed_writes=$(grep -c "store writer: .*retrying" "$work/serve.log" || true)
echo "attitude samples stored: $got of $want"
echo "daemon peak RSS: $peak MB"
echo "failed store writes logged: $failed_writes"
status=0
[ "$got" = "$want" ] || { echo "feeds_load: FAILED: samples were lost"; status=1; }
awk -v p="${p99_ms:-1e9}" 'BEGIN { exit !(p < 10) }' || { echo "feeds_load: FAILED: API p99 ${p99_ms:-?} ms, not under 10 ms"; status=1; }
awk -v r="${peak:-1e9}" 'BEGIN { exit !(r < 100) }' || { echo "feeds_load: FAILED: peak RSS ${peak:-?} MB, not under 100 MB"; status=1; }
exit $status

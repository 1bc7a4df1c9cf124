#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The daemon's first promise under storage faults (issue 28): it never loses what it
# received and stays up. Each case starts the real daemon on loopback:
#   1. a full disk under the raw archive and the store while a station streams: the
#      link stops reading (the station waits, its stream paused, not cut; UDP datagrams
#      are counted dropped), /healthz and /readyz say why; with room again it resumes
#      by itself and stores every sample;
#   2. the same, killed while full and restarted with room: the store holds every
#      sample of what the raw archive took, and no checkpoint claims more bytes than
#      its file holds;
#   3. a store made unwritable (its own disk full), then writable again: the backlog
#      drains, the dropped file lands in done/ with all its samples;
#   4. the database deleted under the daemon: no new empty store is made, the next
#      dropped file stays in the drop directory, /healthz says so, SIGTERM ends it in
#      bounded time;
#   5. the drop directory keeps every byte: two files of one name both kept, a writer
#      that pauses mid-file is not cut in half;
#   6. a damaged store is refused by check-store, serve and ingest;
#   7. a PostgreSQL server of its own (tests/support/postgres_cluster.sh) stopped and
#      started under a live feed: the writer reconnects, nothing lost, /readyz 503
#      meanwhile, SIGTERM in bounded time;
#   8. HTTP: a trailer of 64 KiB, framing the server cannot read, a target without '/';
#   and bad input at the door: CADUs ingested as level-0 packets, a simulate to /dev/full.
# Cases 1-3 mount a tmpfs and need root; without it they are skipped, saying so.
# The daemons it starts are its own, on free loopback ports; it takes about 2 min.
#
#   storage_faults_test.sh STARACC
set -euo pipefail

staracc=${1:?usage: storage_faults_test.sh STARACC}
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d /tmp/staracc-faults.XXXXXX)
daemon=""
cleanup() {
  [ -z "$daemon" ] || kill -KILL "$daemon" 2> /dev/null || true
  for m in "$work"/disk*; do mountpoint -q "$m" 2> /dev/null && umount -l "$m"; done
  [ ! -f "$work/pg/cluster" ] || "$src/tests/support/postgres_cluster.sh" stop "$work/pg" || true
  rm -rf "$work"
}
trap cleanup EXIT
fail() {
  echo "storage_faults_test: FAILED: $*" >&2
  for l in "$work"/*.log; do [ -f "$l" ] && { echo "--- $l"; tail -20 "$l"; } >&2; done
  exit 1
}
say() { echo "storage_faults_test: $*"; }

# A free loopback port.
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
# The attitude and dual samples an SQLite store holds: "attitude|dual".
counts() { sqlite3 "$1" "SELECT (SELECT coalesce(sum(n),0) FROM attitude_block) || '|' || (SELECT count(*) FROM dual_sample)"; }
status_of() { curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$1$2" || true; }
# Waits up to $1 seconds for the shell test $2 (evaluated anew each time) to hold.
wait_for() {
  for _ in $(seq $(($1 * 10))); do eval "$2" && return 0; sleep 0.1; done
  return 1
}
# Starts serve with the arguments given; $daemon is its pid, $api its port.
start_daemon() {
  local log=$1
  shift
  api=$(port)
  "$staracc" serve --listen "127.0.0.1:$api" --settle 0 "$@" >> "$log" 2>&1 &
  daemon=$!
  wait_for 20 'test "$(status_of "$api" /healthz)" != 000' || fail "the daemon did not start ($log)"
}
# SIGTERM, and the seconds it took to end.
stop_daemon() {
  local started=$SECONDS
  kill -TERM "$daemon"
  wait "$daemon" || true
  daemon=""
  stopped_in=$((SECONDS - started))
}
# A station: streams file $2 to port $1 in 64 KiB writes, blocking while the daemon
# does not read; writes the bytes sent to $3 when done.
station() {
  python3 - "$1" "$2" "$3" << 'EOF' &
import socket, sys
port, path, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
s = socket.create_connection(("127.0.0.1", port))
s.settimeout(300)
sent = 0
with open(path, "rb") as f:
    while chunk := f.read(65536):
        s.sendall(chunk)
        sent += len(chunk)
        with open(out + ".progress", "w") as p:
            p.write(str(sent))
s.shutdown(socket.SHUT_WR)
s.recv(1)
open(out, "w").write(str(sent))
EOF
  station_pid=$!
}

say "simulating the passes"
# 24 orbits, 19 MB: more than the kernel's socket buffers on both sides hold, so a
# station the daemon stops reading is made to wait.
"$staracc" simulate --orbits 24 --seed 28 --out "$work/pass.cadu" > /dev/null
"$staracc" simulate --orbits 1 --seed 29 --out "$work/one.cadu" > /dev/null
"$staracc" simulate --orbits 1 --seed 30 --out "$work/other.cadu" > /dev/null
"$staracc" ingest --db "$work/want-pass.db" "$work/pass.cadu" > /dev/null
"$staracc" ingest --db "$work/want-one.db" "$work/one.cadu" > /dev/null
want_pass=$(counts "$work/want-pass.db")
want_one=$(counts "$work/want-one.db")
say "the pass is $(stat -c %s "$work/pass.cadu") bytes, $want_pass attitude|dual samples"

can_mount=0
if [ "$(id -u)" -eq 0 ] && mkdir -p "$work/disk-probe" && mount -t tmpfs -o size=1m tmpfs "$work/disk-probe" 2> /dev/null; then
  umount "$work/disk-probe"
  can_mount=1
fi

# --- 1, 2: a full disk -----------------------------------------------------------------
full_disk() {  # $1: "resume" or "kill"
  local mode=$1
  local disk="$work/disk-$mode"
  mkdir -p "$disk"
  mount -t tmpfs -o size=6m tmpfs "$disk"
  local tcp udp
  tcp=$(port)
  udp=$(port)
  start_daemon "$work/full-$mode.log" --db "$disk/s.db" --raw-dir "$disk/raw" --tcp-listen "127.0.0.1:$tcp" \
    --udp-listen "127.0.0.1:$udp"
  station "$tcp" "$work/pass.cadu" "$work/sent-$mode"
  wait_for 60 'test "$(status_of "$api" /healthz)" = 503' || fail "/healthz never said the disk is full"
  grep -q "raw archive cannot be written" <<< "$(curl -s "http://127.0.0.1:$api/healthz")" ||
    fail "/healthz does not name the raw archive: $(curl -s "http://127.0.0.1:$api/healthz")"
  [ "$(status_of "$api" /readyz)" = 503 ] || fail "/readyz is not 503 on a full disk"
  grep -q '^staracc_link_archive_failing{.*} 1' <<< "$(curl -s "http://127.0.0.1:$api/metrics")" ||
    fail "/metrics has no staracc_link_archive_failing 1"
  sleep 2
  local before after
  before=$(cat "$work/sent-$mode.progress")
  sleep 2
  after=$(cat "$work/sent-$mode.progress")
  [ ! -f "$work/sent-$mode" ] || fail "the station finished although the disk is full"
  [ "$before" = "$after" ] || fail "the station's stream went on ($before, then $after bytes) on a full disk"
  say "full disk: the station paused at $after of $(stat -c %s "$work/pass.cadu") bytes, /healthz 503"
  # UDP cannot make its station wait: the datagrams the archive cannot take are
  # counted dropped (CADUs of 1,028 bytes from the pass's start, stored by TCP anyway).
  # They go on until one is counted, up to 5,000: the store beside the archive may
  # give the disk back a few pages (a WAL checkpoint), which the first ones fill.
  python3 - "$udp" "$work/pass.cadu" "$work/udp-stop-$mode" << 'EOF' &
import os, socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
data = open(sys.argv[2], "rb").read(5000 * 1028)
for i in range(5000):
    if os.path.exists(sys.argv[3]):
        break
    s.sendto(data[i * 1028:(i + 1) * 1028], ("127.0.0.1", int(sys.argv[1])))
    time.sleep(0.002)
EOF
  local sender=$!
  wait_for 20 'grep -q "^staracc_link_datagrams_dropped_total{.*} [1-9]" <<< "$(curl -s "http://127.0.0.1:$api/metrics")"' ||
    fail "no UDP datagram was counted dropped on a full disk"
  touch "$work/udp-stop-$mode"
  wait "$sender"
  if [ "$mode" = kill ]; then
    kill -KILL "$daemon"
    wait "$daemon" 2> /dev/null || true
    daemon=""
    kill "$station_pid" 2> /dev/null || true
    mount -o remount,size=128m "$disk"
    start_daemon "$work/full-$mode.log" --db "$disk/s.db" --raw-dir "$disk/raw" --tcp-listen "127.0.0.1:$tcp"
    stop_daemon
    local files
    files=$(find "$disk/raw" -name '*.raw' -size +0 | sort)  # an empty one is no archive
    # shellcheck disable=SC2086
    "$staracc" ingest --db "$work/want-raw.db" $files > /dev/null
    local want got
    want=$(counts "$work/want-raw.db")
    got=$(counts "$disk/s.db")
    [ "$want" = "$got" ] || fail "after a kill on a full disk the store holds $got samples; its raw archive $want"
    while IFS='|' read -r file offset; do
      [ "$offset" -le "$(stat -c %s "$file")" ] || fail "checkpoint $file at $offset is past its end"
    done < <(sqlite3 "$disk/s.db" "SELECT file, resume_offset FROM raw_checkpoint")
    say "full disk, killed, restarted with room: the store holds every sample the raw archive took ($got)"
  else
    mount -o remount,size=128m "$disk"
    wait_for 120 'test -f "$work/sent-$mode"' || fail "the station did not finish once the disk had room"
    wait_for 60 'test "$(counts "$disk/s.db")" = "$want_pass"' ||
      fail "with room again the store holds $(counts "$disk/s.db") samples, not $want_pass"
    wait_for 20 'test "$(status_of "$api" /healthz)" = 200' || fail "/healthz did not come back to 200"
    stop_daemon
    say "full disk, then room: resumed by itself, every sample stored ($want_pass), stopped in ${stopped_in}s"
  fi
  umount -l "$disk"
}

# --- 3: a store unwritable, then writable -------------------------------------------
# The store's file system filled by another file (the raw archive is elsewhere), then
# emptied: a read-only remount is refused while the daemon has the file open.
unwritable_store() {
  local disk="$work/disk-store"
  mkdir -p "$disk" "$work/ro-drop"
  mount -t tmpfs -o size=64m tmpfs "$disk"
  start_daemon "$work/ro.log" --db "$disk/s.db" --raw-dir "$work/ro-raw" --drop-dir "$work/ro-drop" --drop-settle 0
  dd if=/dev/zero of="$disk/filler" bs=1M status=none 2> /dev/null || true
  cp "$work/one.cadu" "$work/ro-drop/one.cadu"
  wait_for 60 'test "$(status_of "$api" /healthz)" = 503' || fail "/healthz never said the store cannot be written"
  grep -q "the store cannot be written" <<< "$(curl -s "http://127.0.0.1:$api/healthz")" ||
    fail "/healthz does not name the store: $(curl -s "http://127.0.0.1:$api/healthz")"
  [ -f "$work/ro-drop/one.cadu" ] || fail "a file went to done/ while the store could not be written"
  rm -f "$disk/filler"
  wait_for 60 'test -f "$work/ro-drop/done/one.cadu"' || fail "the dropped file was not stored once writable"
  [ "$(counts "$disk/s.db")" = "$want_one" ] || fail "the store holds $(counts "$disk/s.db"), not $want_one"
  wait_for 20 'test "$(status_of "$api" /healthz)" = 200' || fail "/healthz did not come back to 200"
  stop_daemon
  umount -l "$disk"
  say "the store unwritable (its disk full), then writable: the backlog drained, every sample stored"
}

if [ "$can_mount" = 1 ]; then
  full_disk resume
  full_disk kill
  unwritable_store
else
  say "SKIPPED the full-disk and unwritable-store cases: they mount a tmpfs, which needs root"
fi

# --- 5: the drop directory keeps every byte; 8: HTTP ------------------------------------
mkdir -p "$work/drop"
start_daemon "$work/drop.log" --db "$work/d.db" --drop-dir "$work/drop" --drop-settle 3
cp "$work/one.cadu" "$work/drop/pass.cadu"
wait_for 30 'test -f "$work/drop/done/pass.cadu"' || fail "the first pass.cadu was not taken"
cp "$work/other.cadu" "$work/drop/pass.cadu"
wait_for 30 'test -f "$work/drop/done/pass.2.cadu"' || fail "the second pass.cadu was not kept beside the first"
cmp -s "$work/one.cadu" "$work/drop/done/pass.cadu" || fail "done/pass.cadu was written over"
cmp -s "$work/other.cadu" "$work/drop/done/pass.2.cadu" || fail "done/pass.2.cadu is not the second file"
say "two drop files of one name: both kept (done/pass.cadu, done/pass.2.cadu)"

half=$(($(stat -c %s "$work/one.cadu") / 2))
head -c "$half" "$work/one.cadu" > "$work/drop/paused.cadu"
sleep 2
tail -c +$((half + 1)) "$work/one.cadu" >> "$work/drop/paused.cadu"
wait_for 30 'test -f "$work/drop/done/paused.cadu"' || fail "the paused file was not taken"
cmp -s "$work/one.cadu" "$work/drop/done/paused.cadu" || fail "the paused file was taken before it was whole"
say "a writer that paused 2 s mid-file: the file taken whole"

printf 'GET /healthz HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n0\r\nX: %s\r\n\r\n' \
  "$(head -c 65536 /dev/zero | tr '\0' a)" > "$work/trailer.http"
# The server answers 431 and closes; the rest of the request, unread, may reset the
# connection before the client reads the answer, so a reset counts too: what matters
# is the daemon still answering.
answer=$(python3 - "$api" "$work/trailer.http" << 'EOF'
import socket, sys
s = socket.create_connection(("127.0.0.1", int(sys.argv[1])))
try:
    s.sendall(open(sys.argv[2], "rb").read())
    s.shutdown(socket.SHUT_WR)
    print(s.recv(100).split(b"\r\n")[0].decode() or "reset")
except OSError:
    print("reset")
EOF
)
case "$answer" in
  "HTTP/1.1 431 Request Header Fields Too Large" | reset) ;;
  *) fail "a 64 KiB trailer got '$answer'" ;;
esac
te=$(printf 'POST /api/v1/analyses HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked, gzip\r\n\r\n0\r\n\r\n' |
  python3 -c 'import socket,sys; s=socket.create_connection(("127.0.0.1",int(sys.argv[1]))); s.sendall(sys.stdin.buffer.read()); s.shutdown(socket.SHUT_WR); print(s.recv(100).split(b"\r\n")[0].decode())' "$api")
[ "$te" = "HTTP/1.1 400 Bad Request" ] || fail "Transfer-Encoding: chunked, gzip got '$te'"
slash=$(printf 'GET healthz HTTP/1.1\r\nHost: x\r\n\r\n' |
  python3 -c 'import socket,sys; s=socket.create_connection(("127.0.0.1",int(sys.argv[1]))); s.sendall(sys.stdin.buffer.read()); s.shutdown(socket.SHUT_WR); print(s.recv(100).split(b"\r\n")[0].decode())' "$api")
[ "$slash" = "HTTP/1.1 400 Bad Request" ] || fail "'GET healthz' got '$slash'"
say "HTTP: a 64 KiB trailer is a 431 and the daemon stays up; 'chunked, gzip' and a target without '/' are 400"

# --- 4: the database deleted ----------------------------------------------------------
rm -f "$work/d.db" "$work/d.db-wal" "$work/d.db-shm"
cp "$work/one.cadu" "$work/drop/after.cadu"
wait_for 10 'grep -q "d.db was deleted while the daemon ran" "$work/drop.log"' || fail "the log does not say the store was deleted"
wait_for 30 'test "$(status_of "$api" /healthz)" = 503' || fail "/healthz never said the store was deleted"
grep -q "deleted or replaced\|cannot be opened" <<< "$(curl -s "http://127.0.0.1:$api/healthz")" ||
  fail "/healthz does not say the store is gone: $(curl -s "http://127.0.0.1:$api/healthz")"
grep -q "$work" <<< "$(curl -s "http://127.0.0.1:$api/healthz")" && fail "/healthz names a file of the host"
sleep 2
[ -f "$work/drop/after.cadu" ] || fail "a file dropped after the store was deleted left the drop directory"
[ ! -e "$work/d.db" ] || fail "a new store was made in place of the deleted one"
stop_daemon
[ "$stopped_in" -le 12 ] || fail "SIGTERM took ${stopped_in}s with the store gone"
say "the store deleted: no new one made, the drop file kept, /healthz 503, stopped in ${stopped_in}s"

# --- 6: a damaged store ---------------------------------------------------------------
"$staracc" ingest --db "$work/bad.db" "$work/pass.cadu" > /dev/null
size=$(stat -c %s "$work/bad.db")
dd if=/dev/urandom of="$work/bad.db" bs=4096 seek=$((size / 8192)) count=16 conv=notrunc status=none
if "$staracc" check-store --db "$work/bad.db" > /dev/null 2> "$work/check.err"; then fail "check-store passed a damaged store"; fi
grep -q "damaged\|malformed\|not a database" "$work/check.err" || fail "check-store said: $(cat "$work/check.err")"
if "$staracc" ingest --db "$work/bad.db" "$work/one.cadu" > /dev/null 2> "$work/ingest.err"; then fail "ingest wrote into a damaged store"; fi
if timeout 20 "$staracc" serve --db "$work/bad.db" --listen "127.0.0.1:$(port)" 2> "$work/serve-bad.err"; then fail "serve started on a damaged store"; fi
grep -q "damaged\|malformed\|not a database" "$work/serve-bad.err" || fail "serve said: $(tail -3 "$work/serve-bad.err")"
"$staracc" check-store --db "$work/want-pass.db" --full > /dev/null || fail "check-store --full refused a sound store"
say "a damaged store: refused by check-store, ingest and serve"

# --- bad input at the door ---------------------------------------------------------------
if "$staracc" ingest --db "$work/wrong.db" --input packets "$work/one.cadu" > /dev/null 2> "$work/wrong.err"; then
  fail "ingest --input packets of a CADU archive exited 0"
fi
grep -q "give --input cadu" "$work/wrong.err" || fail "ingest --input packets of CADUs said: $(cat "$work/wrong.err")"
if [ -c /dev/full ] && [ -w /dev/full ]; then
  if "$staracc" simulate --orbits 0.1 --out /dev/full > /dev/null 2>&1; then fail "simulate --out /dev/full exited 0"; fi
  [ -c /dev/full ] || fail "simulate replaced /dev/full with a file"
fi
say "CADUs read as packets are refused naming --input cadu; simulate --out /dev/full fails"

# --- 7: PostgreSQL stopped and started under a live feed --------------------------------
if ls /usr/lib/postgresql/*/bin/initdb > /dev/null 2>&1; then
  mkdir -p "$work/pg"
  # A server that crashes must keep what it committed: synchronous commits, as
  # PostgreSQL's default is (the test clusters' is off, for speed).
  export STARACC_PG_SYNCHRONOUS_COMMIT=on
  "$src/tests/support/postgres_cluster.sh" start "$work/pg" > /dev/null
  socket=$(cat "$work/pg/socket")
  psql -qX "postgresql:///postgres?host=$socket&user=staracc" -c "CREATE DATABASE faults"
  uri="postgresql:///faults?host=$socket&user=staracc"
  tcp=$(port)
  start_daemon "$work/pg.log" --db "$uri" --raw-dir "$work/pg-raw" --tcp-listen "127.0.0.1:$tcp"
  station "$tcp" "$work/pass.cadu" "$work/sent-pg"
  sleep 1
  "$src/tests/support/postgres_cluster.sh" halt "$work/pg"
  wait_for 30 'test "$(status_of "$api" /readyz)" = 503' || fail "/readyz never said PostgreSQL is gone"
  sleep 4
  "$src/tests/support/postgres_cluster.sh" resume "$work/pg"
  wait_for 120 'test -f "$work/sent-pg"' || fail "the station did not finish after PostgreSQL came back"
  pg_counts() { psql -qXAt "$uri" -c "SELECT (SELECT coalesce(sum(n),0) FROM attitude_block) || '|' || (SELECT count(*) FROM dual_sample)"; }
  wait_for 60 'test "$(pg_counts)" = "$want_pass"' || fail "after the restart PostgreSQL holds $(pg_counts), not $want_pass"
  wait_for 20 'test "$(status_of "$api" /readyz)" = 200' || fail "/readyz did not come back to 200"
  stop_daemon
  [ "$stopped_in" -le 12 ] || fail "SIGTERM took ${stopped_in}s"
  say "PostgreSQL stopped 4 s and started under a feed: reconnected, every sample stored ($want_pass)"
else
  say "SKIPPED the PostgreSQL restart case: no PostgreSQL server installed"
fi
say "passed"

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# A throwaway PostgreSQL 15 cluster for the tests and benchmarks: Debian's initdb and
# pg_ctl into a temporary directory, listening on a Unix socket only (no TCP port to
# collide with), trusting local connections as the role "staracc".
#
#   postgres_cluster.sh start DIR   starts one; writes DIR/socket (the socket's
#                                   directory) and DIR/url (a libpq URI of the
#                                   database "postgres")
#   postgres_cluster.sh replica PRIMARY_DIR DIR
#                                   starts a streaming replica of the cluster of
#                                   PRIMARY_DIR (pg_basebackup -R: a hot standby
#                                   following its WAL), with DIR/socket and DIR/url
#   postgres_cluster.sh stop DIR    stops it and removes its files
#   postgres_cluster.sh halt DIR    stops its server at once (-m immediate, as a crash
#                                   would), keeping its files
#   postgres_cluster.sh resume DIR  starts a halted server again, on the same socket
#
# PostgreSQL refuses to run as root, so as root the server runs as the unprivileged
# system user staracc-pg (made when absent); the tests connect over the socket as
# the role staracc whoever they run as.
set -euo pipefail

usage="usage: postgres_cluster.sh start|stop|halt|resume DIR, or replica PRIMARY_DIR DIR"
action=${1:?$usage}
if [ "$action" = replica ]; then
  primary=${2:?$usage}
  dir=${3:?$usage}
else
  dir=${2:?$usage}
fi
bin=$(ls -d /usr/lib/postgresql/*/bin 2> /dev/null | sort -V | tail -1)
[ -x "$bin/initdb" ] || { echo "postgres_cluster: no PostgreSQL server (deploy/install-deps.sh installs it)" >&2; exit 1; }

as_server=()
if [ "$(id -u)" -eq 0 ]; then
  id staracc-pg > /dev/null 2>&1 ||
    useradd --system --no-create-home --shell /usr/sbin/nologin staracc-pg
  as_server=(runuser -u staracc-pg --)
fi

stop() {
  [ -f "$dir/cluster" ] || return 0
  local cluster
  cluster=$(cat "$dir/cluster")
  "${as_server[@]}" "$bin/pg_ctl" -D "$cluster/data" -m immediate stop > /dev/null 2>&1 || true
  rm -rf "$cluster"
  rm -f "$dir/cluster" "$dir/socket" "$dir/url"
}

# A new directory for a cluster's files, under /tmp, not the build tree: the server's
# user must reach it, and a socket's path must be short (107 bytes).
new_cluster() {
  cluster=$(mktemp -d /tmp/staracc-pg.XXXXXX)
  chmod 755 "$cluster"
  echo "$cluster" > "$dir/cluster"
  [ ${#as_server[@]} -eq 0 ] || chown staracc-pg "$cluster"
}

# Starts the server of $cluster/data on a socket in $cluster, and says where.
#
# fsync off: a test cluster need not survive a power cut, and it is much faster. A
# benchmark sets STARACC_PG_FSYNC=on: then it is as durable as the SQLite store
# (synchronous_commit off, as WAL's synchronous=NORMAL: a crash of the process or the
# server loses nothing committed, a power cut may lose the last commits).
#
# STARACC_PG_SYNCHRONOUS_COMMIT=on makes a commit wait for its WAL to be written: what
# a test that crashes the server (postgres_cluster.sh halt) needs, since with it off a
# server crash loses the commits of its last few hundred milliseconds.
start_server() {
  local fsync=${STARACC_PG_FSYNC:-off}
  local synchronous_commit=${STARACC_PG_SYNCHRONOUS_COMMIT:-off}
  "${as_server[@]}" "$bin/pg_ctl" -D "$cluster/data" -l "$cluster/server.log" -w \
    -o "-k $cluster -c listen_addresses= -c fsync=$fsync -c synchronous_commit=$synchronous_commit -c max_connections=200" \
    start > /dev/null ||
    { cat "$cluster/server.log" >&2; exit 1; }
  echo "$cluster" > "$dir/socket"
  echo "postgresql:///postgres?host=$cluster&user=staracc" > "$dir/url"
}

case $action in
  halt)
    cluster=$(cat "$dir/cluster")
    "${as_server[@]}" "$bin/pg_ctl" -D "$cluster/data" -m immediate stop > /dev/null
    ;;
  resume)
    cluster=$(cat "$dir/cluster")
    start_server
    ;;
  start)
    mkdir -p "$dir"
    stop  # a cluster a killed run left behind
    new_cluster
    "${as_server[@]}" "$bin/initdb" -D "$cluster/data" -U staracc --auth=trust -E UTF8 \
      --no-sync > "$cluster/initdb.log" 2>&1 ||
      { cat "$cluster/initdb.log" >&2; exit 1; }
    start_server
    echo "postgres_cluster: running, socket in $cluster"
    ;;
  replica)
    mkdir -p "$dir"
    stop
    [ -f "$primary/socket" ] || { echo "postgres_cluster: no cluster runs in $primary" >&2; exit 1; }
    new_cluster
    # The primary's whole data directory, with standby.signal and the primary's
    # address (-R): started, it replays the primary's WAL as it comes, read-only.
    "${as_server[@]}" "$bin/pg_basebackup" -h "$(cat "$primary/socket")" -U staracc \
      -D "$cluster/data" -R -X stream --checkpoint=fast --no-sync > "$cluster/basebackup.log" 2>&1 ||
      { cat "$cluster/basebackup.log" >&2; exit 1; }
    start_server
    echo "postgres_cluster: replica running, socket in $cluster"
    ;;
  stop)
    stop
    echo "postgres_cluster: stopped"
    ;;
  *)
    echo "$usage" >&2
    exit 2
    ;;
esac

#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Writes staracc(1), gzipped, from the help texts themselves (help2man), so that the
# manual and `--help` cannot disagree: the overview from `staracc --help`, then each
# command's whole `--help` in COMMANDS, and the files, environment and exit status.
#
#   make_manpage.sh STARACC_BINARY OUT.1.gz
set -euo pipefail
staracc=$1
out=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# roff: a line must not start with a dot or a quote, and a backslash is \e.
as_roff() { sed -e 's/\\/\\e/g' -e "s/^\([.']\)/\\\\\&\1/"; }

{
  echo "[COMMANDS]"
  for command in serve ingest process analyze simulate check-config check-store; do
    echo ".SS $command"
    echo ".nf"
    "$staracc" "$command" --help | as_roff
    echo ".fi"
  done
  cat <<'SECTIONS'
[EXIT STATUS]
.TP
.B 0
success
.TP
.B 1
the command failed (a file, the store or the data); the message says which
.TP
.B 2
usage: an unknown option or a value out of range
[ENVIRONMENT]
.TP
.B STARACC_MISSION
the mission dictionary a command uses when given no \-\-mission (default: PuJiang\-1, compiled in)
.TP
.B STARACC_DATA_DIR
where installed dictionaries are looked up by name (default: ../share/staracc from the executable)
[FILES]
.TP
.I /etc/staracc/staracc.json
the daemon's configuration (commented; docs/operations.md)
.TP
.I /usr/share/staracc/missions/
the installed mission dictionaries; \-\-mission NAME loads NAME.json from here
.TP
.I /var/lib/staracc/
the store and the drop directory of the packaged service
[SEE ALSO]
The documents in /usr/share/doc/staracc/docs: operations.md (running the daemon),
methods.md (the figures), link.md (the downlink and dictionaries), alerts.md, store.md.
SECTIONS
} > "$work/include"

help2man --no-info --section 1 --source "StarAcc" \
  --name "in-flight star tracker accuracy service" \
  --include "$work/include" "$staracc" > "$work/staracc.1"
gzip -9n -c "$work/staracc.1" > "$out"

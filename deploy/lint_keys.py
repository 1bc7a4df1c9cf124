#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The clang-tidy cache's key of each translation unit (deploy/lint.sh).

A unit's key is a SHA-256 over what clang-tidy's verdict depends on: its version,
the .clang-tidy files, the unit's compile command, and the bytes of the unit and of
every file it includes (the project's and the system's), as the last build's
dependency records (`ninja -t deps`) list them. A unit whose key lint.sh has seen pass
is not checked again; any edit of the unit, of a header it includes, of the flags, of
the checks, or another clang-tidy or library version makes a new key.

Paths inside the checkout are keyed relative to it, so that a key does not depend on
where the checkout is: a key recorded in deploy/lint-passed.txt on one machine is the
key CI computes for the same inputs in its own clone.

    lint_keys.py BUILD_DIR UNIT...     prints "KEY UNIT" for each unit it can key

A unit the build has no record of (not built yet, or built since) gets no line, and
lint.sh checks it.
"""
import hashlib
import json
import os
import shlex
import subprocess
import sys


def main():
    build, units = sys.argv[1], sys.argv[2:]
    root = os.getcwd()
    version = subprocess.run(["clang-tidy", "--version"], capture_output=True, text=True).stdout
    config = b"".join(open(p, "rb").read() for p in (".clang-tidy", "tests/.clang-tidy")
                      if os.path.exists(p))
    commands = {}
    for entry in json.load(open(os.path.join(build, "compile_commands.json"))):
        words = shlex.split(entry["command"])
        output = words[words.index("-o") + 1] if "-o" in words else None
        # The checkout's own path is not an input of the verdict.
        command = entry["command"].replace(root + "/", "").replace(root, ".")
        commands[os.path.relpath(entry["file"], root)] = (command, output)
    deps = read_deps(build)
    digests = {}

    def digest(path):
        if path not in digests:
            with open(path, "rb") as f:
                digests[path] = hashlib.sha256(f.read()).hexdigest()
        return digests[path]

    for unit in units:
        command, output = commands.get(unit, (None, None))
        files = deps.get(output)
        if command is None or files is None:
            continue
        h = hashlib.sha256()
        h.update(version.encode() + config + command.encode())
        try:
            h.update(unit.encode() + digest(unit).encode())
            for path in sorted(files):  # relative to the build directory, or absolute
                full = os.path.normpath(os.path.join(build, path))
                name = os.path.relpath(full, root) if full.startswith(root + "/") else full
                h.update(name.encode() + digest(full).encode())
        except OSError:
            continue  # a header gone since the build: check the unit
        print(h.hexdigest(), unit)


def read_deps(build):
    """Object -> the files it was compiled from, from ninja's records."""
    text = subprocess.run(["ninja", "-C", build, "-t", "deps"], capture_output=True,
                          text=True).stdout
    deps, current = {}, None
    for line in text.splitlines():
        if not line.strip():
            current = None
        elif not line.startswith(" "):
            obj, _, rest = line.partition(": ")
            current = None if "(VALID)" not in rest else deps.setdefault(obj, [])
        elif current is not None:
            current.append(line.strip())
    return deps


if __name__ == "__main__":
    main()

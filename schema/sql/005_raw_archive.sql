-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 5: what the daemon needs to lose nothing across a crash.

-- Every byte a live link receives is appended to a raw archive file before it is
-- decoded (docs/store.md, "Raw archives"). Each stored batch records, in its own
-- transaction, the offset in its file from which decoding again would emit every
-- sample not yet stored; a restart decodes each file that is not closed from there.
CREATE TABLE raw_checkpoint (
  file          TEXT PRIMARY KEY,     -- the raw archive file, as the daemon names it
  resume_offset INTEGER NOT NULL,     -- bytes of the file whose samples are all stored
  closed        INTEGER NOT NULL,     -- 1: the feed ended and every sample is stored
  updated_at    REAL NOT NULL         -- unix seconds
) WITHOUT ROWID;

-- A job's result and its alert evaluation are two transactions (the rules read the
-- stored result). A job is stored not yet evaluated, and the evaluation's last
-- transaction marks it; a job that a crash left done but not evaluated is evaluated
-- at the next start (the orbit rules ignore an orbit they have seen, so an
-- evaluation interrupted half way is finished, not repeated).
ALTER TABLE job ADD COLUMN evaluated INTEGER NOT NULL DEFAULT 1;

-- The link counters of each link's open window for the link alert rules, so that a
-- restart goes on with the window it had instead of starting an empty one.
CREATE TABLE link_window (
  link       TEXT PRIMARY KEY,
  counters   TEXT NOT NULL,           -- link::counters_json of the window so far
  updated_at REAL NOT NULL
) WITHOUT ROWID;

-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 2: the orbits found in the dual-unit samples (METHODS §5) and
-- one accuracy job per orbit, kept here so that jobs survive a restart.

CREATE TABLE orbit (
  number            INTEGER PRIMARY KEY,  -- the OBC's orbit number
  start             REAL NOT NULL,        -- OBC time of the first dual sample of the orbit
  end               REAL,                 -- start of the next orbit, once it has arrived
  first_arg_lat_deg REAL NOT NULL,        -- argument of latitude of that first sample
  partial           INTEGER NOT NULL,     -- its start was not received (first_arg_lat_deg > 5)
  complete          INTEGER NOT NULL,     -- samples of the next orbit have arrived
  data_mark         INTEGER NOT NULL,     -- samples stored in [start, end): grows with late data
  changed_at        REAL NOT NULL         -- when data_mark or end last changed, unix seconds
);

CREATE TABLE job (
  orbit       INTEGER PRIMARY KEY REFERENCES orbit (number),  -- one job per orbit, re-run in place
  state       TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
  reason      TEXT,                       -- why it failed
  queued_at   TEXT NOT NULL,
  started_at  TEXT,
  finished_at TEXT,
  runs        INTEGER NOT NULL DEFAULT 0,
  data_mark   INTEGER,                    -- the orbit's data_mark the last run saw
  duration_s  REAL,
  result      TEXT                        -- the interval result JSON (docs/methods.md)
);

CREATE INDEX job_state ON job (state);

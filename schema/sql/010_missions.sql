-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 10: several missions in one store (issue 15).
--
-- A constellation's satellites share one store: each mission's units, dual samples,
-- orbits, jobs, commit log and alerts carry its mission_id, and an orbit number or a
-- rule's subject is unique only within its mission. The 2 s blocks and the orbit-frame
-- angles belong to a unit, and a unit to its mission, so they need no column. An
-- ingest source keeps its mission but stays named by its file or link alone, as do
-- the raw checkpoints and link windows: a file or a link is one mission's already.
--
-- The store's data so far becomes mission 1, unnamed (''): the first process that
-- opens the store with a mission dictionary gives it that mission's name
-- (Store::open). SQLite cannot change a primary key in place, so the tables whose key
-- gains the mission are rebuilt, as its ALTER TABLE page says: a new table, the rows
-- copied, the old one dropped, the new one renamed (Store::open turns foreign keys off
-- around a migration and checks them before it commits).

CREATE TABLE mission (
  id         INTEGER PRIMARY KEY,
  name       TEXT NOT NULL UNIQUE,      -- the dictionary's "mission"; '' until one names it
  orbits_seq INTEGER NOT NULL DEFAULT 0, -- the commit log seen by its orbit refresh
  dictionary TEXT                        -- the JSON its writer last used, for readers
);
INSERT INTO mission (id, name, orbits_seq)
  VALUES (1, '', coalesce((SELECT value FROM meta WHERE key = 'orbits_seq'), 0));
DELETE FROM meta WHERE key = 'orbits_seq';

CREATE TABLE unit_v10 (
  id         INTEGER PRIMARY KEY,
  mission_id INTEGER NOT NULL REFERENCES mission (id),
  name       TEXT NOT NULL,
  UNIQUE (mission_id, name)
);
INSERT INTO unit_v10 (id, mission_id, name) SELECT id, 1, name FROM unit;
DROP TABLE unit;
ALTER TABLE unit_v10 RENAME TO unit;

CREATE TABLE dual_sample_v10 (
  mission_id  INTEGER NOT NULL REFERENCES mission (id),
  time        REAL NOT NULL,            -- OBC sampling time
  orbit       INTEGER NOT NULL,
  arg_lat_deg REAL NOT NULL,
  time_a REAL NOT NULL, qa0 REAL NOT NULL, qa1 REAL NOT NULL, qa2 REAL NOT NULL, qa3 REAL NOT NULL,
  valid_a INTEGER NOT NULL,
  time_b REAL NOT NULL, qb0 REAL NOT NULL, qb1 REAL NOT NULL, qb2 REAL NOT NULL, qb3 REAL NOT NULL,
  valid_b INTEGER NOT NULL,
  source_id   INTEGER REFERENCES ingest_source (id),
  PRIMARY KEY (mission_id, time)
) WITHOUT ROWID;
INSERT INTO dual_sample_v10
  SELECT 1, time, orbit, arg_lat_deg, time_a, qa0, qa1, qa2, qa3, valid_a, time_b, qb0, qb1, qb2,
         qb3, valid_b, source_id
  FROM dual_sample;
DROP TABLE dual_sample;
ALTER TABLE dual_sample_v10 RENAME TO dual_sample;
CREATE INDEX dual_sample_orbit_time ON dual_sample (mission_id, orbit, time);

CREATE TABLE orbit_v10 (
  mission_id        INTEGER NOT NULL REFERENCES mission (id),
  number            INTEGER NOT NULL,     -- the OBC's orbit number
  start             REAL NOT NULL,        -- OBC time of the first dual sample of the orbit
  end               REAL,                 -- start of the next orbit, once it has arrived
  first_arg_lat_deg REAL NOT NULL,        -- argument of latitude of that first sample
  partial           INTEGER NOT NULL,     -- its start was not received (first_arg_lat_deg > 5)
  complete          INTEGER NOT NULL,     -- samples of the next orbit have arrived
  data_mark         INTEGER NOT NULL,     -- samples stored in [start, end): grows with late data
  changed_at        REAL NOT NULL,        -- when data_mark or end last changed, unix seconds
  PRIMARY KEY (mission_id, number)
);
INSERT INTO orbit_v10
  SELECT 1, number, start, end, first_arg_lat_deg, partial, complete, data_mark, changed_at
  FROM orbit;
DROP TABLE orbit;
ALTER TABLE orbit_v10 RENAME TO orbit;
CREATE INDEX orbit_start ON orbit (mission_id, start);

CREATE TABLE job_v10 (
  mission_id  INTEGER NOT NULL,
  orbit       INTEGER NOT NULL,           -- one job per orbit, re-run in place
  state       TEXT NOT NULL CHECK (state IN ('queued', 'running', 'done', 'failed')),
  reason      TEXT,                       -- why it failed
  queued_at   TEXT NOT NULL,
  started_at  TEXT,
  finished_at TEXT,
  runs        INTEGER NOT NULL DEFAULT 0,
  data_mark   INTEGER,                    -- the orbit's data_mark the last run saw
  duration_s  REAL,
  result      TEXT,                       -- the interval result JSON (docs/methods.md)
  evaluated   INTEGER NOT NULL DEFAULT 1, -- its alert steps are done
  leased_by   TEXT,                       -- host:pid:start of the claiming process
  lease_until REAL,                       -- unix seconds
  PRIMARY KEY (mission_id, orbit),
  FOREIGN KEY (mission_id, orbit) REFERENCES orbit (mission_id, number)
);
INSERT INTO job_v10
  SELECT 1, orbit, state, reason, queued_at, started_at, finished_at, runs, data_mark,
         duration_s, result, evaluated, leased_by, lease_until
  FROM job;
DROP TABLE job;
ALTER TABLE job_v10 RENAME TO job;
CREATE INDEX job_claim ON job (mission_id, state, queued_at, orbit);
CREATE INDEX job_lease ON job (mission_id, state, lease_until);

ALTER TABLE ingest_source ADD COLUMN mission_id INTEGER NOT NULL DEFAULT 1 REFERENCES mission (id);

ALTER TABLE commit_log ADD COLUMN mission_id INTEGER NOT NULL DEFAULT 1 REFERENCES mission (id);
CREATE INDEX commit_log_mission ON commit_log (mission_id, seq);

ALTER TABLE alert ADD COLUMN mission_id INTEGER NOT NULL DEFAULT 1 REFERENCES mission (id);
DROP INDEX alert_one_open;
CREATE UNIQUE INDEX alert_one_open ON alert (mission_id, rule, subject, backfill)
  WHERE state = 'open';
DROP INDEX alert_updated;
CREATE INDEX alert_updated ON alert (mission_id, updated_at);

CREATE TABLE alert_track_v10 (
  mission_id    INTEGER NOT NULL REFERENCES mission (id),
  rule          TEXT NOT NULL,
  subject       TEXT NOT NULL,
  backfill      INTEGER NOT NULL,
  breach_streak INTEGER NOT NULL,
  clear_streak  INTEGER NOT NULL,
  last_orbit    INTEGER,
  PRIMARY KEY (mission_id, rule, subject, backfill)
) WITHOUT ROWID;
INSERT INTO alert_track_v10
  SELECT 1, rule, subject, backfill, breach_streak, clear_streak, last_orbit FROM alert_track;
DROP TABLE alert_track;
ALTER TABLE alert_track_v10 RENAME TO alert_track;

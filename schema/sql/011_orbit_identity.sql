-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 11: an orbit is what the telemetry says it is (docs/store.md,
-- "Orbit identity").
--
-- The on-board orbit counter (ICD §4) restarts after an on-board reset, and an older
-- archive arriving late carries numbers the store already has: orbit 3 of December and
-- orbit 3 of January are two orbits. Up to version 10 the number was the orbit's key,
-- so the second moved the first's boundaries and kept its job. Now each orbit has an
-- id of the store's, given when it is first found and never changed; the number is an
-- attribute, and two orbits may share it. Jobs, alerts and their events name orbits
-- by id; the numbers they held are turned into ids here (each was unique within its
-- mission until now).
CREATE TABLE orbit_v11 (
  id                INTEGER PRIMARY KEY,  -- the store's, stable: jobs, alerts and the API use it
  mission_id        INTEGER NOT NULL REFERENCES mission (id),
  number            INTEGER NOT NULL,     -- the on-board orbit counter; may repeat
  start             REAL NOT NULL,        -- on-board time of the orbit's first dual sample
  end               REAL,                 -- the next orbit's start, at most 1.25 periods on
  first_arg_lat_deg REAL NOT NULL,        -- argument of latitude of that first sample
  partial           INTEGER NOT NULL,     -- its start was not received (first_arg_lat_deg > 5)
  complete          INTEGER NOT NULL,     -- samples after its end have arrived
  data_mark         INTEGER NOT NULL,     -- samples stored in [start, end): grows with late data
  changed_at        REAL NOT NULL         -- when data_mark or the bounds last changed, unix seconds
);
INSERT INTO orbit_v11 (id, mission_id, number, start, end, first_arg_lat_deg, partial, complete,
                       data_mark, changed_at)
  SELECT row_number() OVER (ORDER BY mission_id, start, number), mission_id, number, start, end,
         first_arg_lat_deg, partial, complete, data_mark, changed_at
  FROM orbit;

CREATE TABLE job_v11 (
  orbit_id    INTEGER PRIMARY KEY REFERENCES orbit_v11 (id),  -- one job per orbit, re-run in place
  mission_id  INTEGER NOT NULL REFERENCES mission (id),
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
  lease_until REAL                        -- unix seconds
);
INSERT INTO job_v11
  SELECT o.id, j.mission_id, j.state, j.reason, j.queued_at, j.started_at, j.finished_at, j.runs,
         j.data_mark, j.duration_s, j.result, j.evaluated, j.leased_by, j.lease_until
  FROM job j JOIN orbit_v11 o ON o.mission_id = j.mission_id AND o.number = j.orbit;

-- Alerts: their orbits as ids (first_orbit, last_orbit, an event's orbit, a track's
-- newest orbit evaluated).
UPDATE alert SET
  first_orbit = (SELECT o.id FROM orbit_v11 o
                 WHERE o.mission_id = alert.mission_id AND o.number = alert.first_orbit),
  last_orbit = (SELECT o.id FROM orbit_v11 o
                WHERE o.mission_id = alert.mission_id AND o.number = alert.last_orbit);
UPDATE alert_event SET orbit =
  (SELECT o.id FROM orbit_v11 o JOIN alert a ON a.mission_id = o.mission_id
   WHERE a.id = alert_event.alert_id AND o.number = alert_event.orbit)
  WHERE orbit IS NOT NULL;
UPDATE alert_track SET last_orbit =
  (SELECT o.id FROM orbit_v11 o
   WHERE o.mission_id = alert_track.mission_id AND o.number = alert_track.last_orbit)
  WHERE last_orbit IS NOT NULL;

DROP TABLE job;
DROP TABLE orbit;
ALTER TABLE orbit_v11 RENAME TO orbit;
ALTER TABLE job_v11 RENAME TO job;
CREATE INDEX orbit_start ON orbit (mission_id, start);
CREATE INDEX orbit_number ON orbit (mission_id, number, start);
CREATE INDEX job_claim ON job (mission_id, state, queued_at, orbit_id);
CREATE INDEX job_lease ON job (mission_id, state, lease_until);

-- Where the counter did not count on: the first orbit after a reset (its number went
-- back), a number found again at another time (an older archive, or a reset that
-- returned to it), or a jump forward by more than the time between the orbits.
CREATE TABLE orbit_counter_event (
  orbit_id        INTEGER PRIMARY KEY REFERENCES orbit (id),
  mission_id      INTEGER NOT NULL REFERENCES mission (id),
  kind            TEXT NOT NULL CHECK (kind IN ('back', 'repeat', 'jump')),
  previous_number INTEGER,                -- the orbit before it in time, if any
  number          INTEGER NOT NULL,
  at              REAL NOT NULL,          -- on-board time of the orbit's start
  found_at        TEXT NOT NULL
);
CREATE INDEX orbit_counter_event_time ON orbit_counter_event (mission_id, at);

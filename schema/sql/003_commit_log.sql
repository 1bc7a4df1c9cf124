-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 3: which time spans each committed batch of samples touched,
-- so that finding the orbits after new data reads only the orbits that data is in,
-- not a year of samples every second.

CREATE TABLE commit_log (
  seq          INTEGER PRIMARY KEY AUTOINCREMENT,
  source_id    INTEGER REFERENCES ingest_source (id),
  min_time     REAL NOT NULL,   -- the earliest and latest sample time stored by the batch
  max_time     REAL NOT NULL,
  committed_at REAL NOT NULL    -- unix seconds
);

CREATE TABLE meta (
  key   TEXT PRIMARY KEY,
  value
) WITHOUT ROWID;

-- Orbit lookups: the first sample of an orbit, and the next orbit received.
CREATE INDEX dual_sample_orbit_time ON dual_sample (orbit, time);

-- A store of version 2 already holds samples: one entry spanning them all, so the
-- first refresh after this migration looks at every orbit once.
INSERT INTO commit_log (source_id, min_time, max_time, committed_at)
SELECT NULL, min(t), max(t), 0 FROM (
  SELECT min(time) AS t FROM dual_sample UNION ALL SELECT max(time) FROM dual_sample
  UNION ALL SELECT min(time) FROM attitude_sample UNION ALL SELECT max(time) FROM attitude_sample
) WHERE t IS NOT NULL HAVING count(t) > 0;

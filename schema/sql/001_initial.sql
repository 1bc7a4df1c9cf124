-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 1: the decoded downlink and where it came from.
-- Values are kept as decoded: REAL is the 8-byte IEEE double the decoder made
-- (q = raw × 2^-30 and CUC times are exact in a double), so a sample read back is
-- bit-identical to what was in the packet. Each sample has a unique key, so ingesting
-- an archive again, or two stations' overlapping archives, stores it once.

CREATE TABLE unit (
  id   INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE
);

CREATE TABLE ingest_source (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL UNIQUE,     -- archive path, or link name
  kind        TEXT NOT NULL,            -- 'file', 'tcp', 'udp'
  size_bytes  INTEGER,
  state       TEXT NOT NULL CHECK (state IN ('running', 'complete', 'failed')),
  started_at  TEXT NOT NULL,            -- ISO 8601 UTC
  finished_at TEXT,
  counters    TEXT,                     -- JSON: the link counters of the last ingest
  stored      TEXT,                     -- JSON: samples stored and duplicates per kind and unit
  error       TEXT
);

CREATE TABLE attitude_sample (
  unit_id   INTEGER NOT NULL REFERENCES unit (id),
  time      REAL NOT NULL,              -- exposure mid-time, unix seconds
  q0 REAL NOT NULL, q1 REAL NOT NULL, q2 REAL NOT NULL, q3 REAL NOT NULL,
  valid     INTEGER NOT NULL,
  mode      INTEGER NOT NULL,
  source_id INTEGER REFERENCES ingest_source (id),
  PRIMARY KEY (unit_id, time)
) WITHOUT ROWID;

CREATE TABLE aux_sample (
  unit_id         INTEGER NOT NULL REFERENCES unit (id),
  time            REAL NOT NULL,
  gray_dn         REAL,
  detected        INTEGER,
  guide           INTEGER,
  attitude_stars  INTEGER,
  mount_temp_c    REAL,
  detector_temp_c REAL,
  integration_ms  REAL,
  source_id       INTEGER REFERENCES ingest_source (id),
  PRIMARY KEY (unit_id, time)
) WITHOUT ROWID;

CREATE TABLE orbit_angle_sample (
  unit_id   INTEGER NOT NULL REFERENCES unit (id),
  time      REAL NOT NULL,
  roll_deg  REAL NOT NULL,
  pitch_deg REAL NOT NULL,
  yaw_deg   REAL NOT NULL,
  valid     INTEGER NOT NULL,
  source_id INTEGER REFERENCES ingest_source (id),
  PRIMARY KEY (unit_id, time)
) WITHOUT ROWID;

CREATE TABLE dual_sample (
  time        REAL PRIMARY KEY,         -- OBC sampling time
  orbit       INTEGER NOT NULL,
  arg_lat_deg REAL NOT NULL,
  time_a REAL NOT NULL, qa0 REAL NOT NULL, qa1 REAL NOT NULL, qa2 REAL NOT NULL, qa3 REAL NOT NULL,
  valid_a INTEGER NOT NULL,
  time_b REAL NOT NULL, qb0 REAL NOT NULL, qb1 REAL NOT NULL, qb2 REAL NOT NULL, qb3 REAL NOT NULL,
  valid_b INTEGER NOT NULL,
  source_id   INTEGER REFERENCES ingest_source (id)
) WITHOUT ROWID;

CREATE INDEX dual_sample_orbit ON dual_sample (orbit);

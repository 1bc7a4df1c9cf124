-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 8: each unit's 2 s series, attitude and aux samples, in
-- blocks of columns (lib/store/src/sample_blocks.hpp has the layout): one row per unit
-- and 1024 s, where there was a row per sample. A reprocessing reads an orbit of two
-- units in about thirty rows instead of 12 000 (issue 10). A sample's key is still
-- (unit, time): ingest merges each batch into its blocks and stores a time once.
--
-- The rows of a store of version 7 are packed into blocks, and their tables dropped,
-- by Store::open right after this file (store.cpp: pack_sample_rows), in the same
-- transaction: an interrupted upgrade leaves the store at version 7, as it was.

CREATE TABLE IF NOT EXISTS attitude_block (
  unit_id    INTEGER NOT NULL REFERENCES unit (id),
  block      INTEGER NOT NULL,       -- floor(time / 1024 s)
  first_time REAL NOT NULL,          -- of its samples, which are sorted by time
  last_time  REAL NOT NULL,
  n          INTEGER NOT NULL CHECK (n > 0),
  data       BLOB NOT NULL,
  PRIMARY KEY (unit_id, block)
);

CREATE TABLE IF NOT EXISTS aux_block (
  unit_id    INTEGER NOT NULL REFERENCES unit (id),
  block      INTEGER NOT NULL,
  first_time REAL NOT NULL,
  last_time  REAL NOT NULL,
  n          INTEGER NOT NULL CHECK (n > 0),
  data       BLOB NOT NULL,
  PRIMARY KEY (unit_id, block)
);

-- Sample counts without reading the blocks: the samples of a unit (the API's unit
-- list sums a year's 31 000 blocks a unit) and of an interval (a read's one
-- allocation) come from these indexes alone.
CREATE INDEX IF NOT EXISTS attitude_block_count ON attitude_block (unit_id, block, n);
CREATE INDEX IF NOT EXISTS aux_block_count ON aux_block (unit_id, block, n);

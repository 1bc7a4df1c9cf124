-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 4: anomaly alerts (docs/alerts.md). An alert is one rule
-- out of limits for one subject (a unit and axis, the pair, a link, the jobs); its
-- events are its history; the outbox holds the webhook notifications still to send,
-- written in the same transaction as the event, so a crash loses none.

CREATE TABLE alert (
  id            INTEGER PRIMARY KEY,
  rule          TEXT NOT NULL,
  subject       TEXT NOT NULL,
  backfill      INTEGER NOT NULL,         -- from an orbit older than the backfill age
  severity      TEXT NOT NULL CHECK (severity IN ('warning', 'critical')),
  state         TEXT NOT NULL CHECK (state IN ('open', 'cleared')),
  opened_at     TEXT NOT NULL,
  updated_at    TEXT NOT NULL,
  cleared_at    TEXT,
  first_orbit   INTEGER,                  -- null for link and job rules without an orbit
  last_orbit    INTEGER,
  last_value    REAL NOT NULL,
  peak_value    REAL NOT NULL,            -- the value furthest out of limits
  limit_value   REAL NOT NULL,
  count         INTEGER NOT NULL,         -- evaluations while open, the opening one included
  message       TEXT NOT NULL,
  acked_by      TEXT,
  acked_at      TEXT,
  ack_comment   TEXT,
  shelved_until REAL,                     -- unix seconds
  shelved_by    TEXT,
  shelve_comment TEXT
);

-- Opened once per rule and subject: at most one open alert of each (live and backfill
-- apart, so that reprocessing an old archive never touches what operators watch now).
CREATE UNIQUE INDEX alert_one_open ON alert (rule, subject, backfill) WHERE state = 'open';
CREATE INDEX alert_updated ON alert (updated_at);

CREATE TABLE alert_event (
  id       INTEGER PRIMARY KEY,
  alert_id INTEGER NOT NULL REFERENCES alert (id),
  at       TEXT NOT NULL,
  kind     TEXT NOT NULL CHECK (kind IN ('open', 'update', 'escalate', 'clear', 'ack', 'shelve', 'unshelve')),
  severity TEXT NOT NULL,
  orbit    INTEGER,
  value    REAL,
  actor    TEXT,
  comment  TEXT
);
CREATE INDEX alert_event_alert ON alert_event (alert_id, id);

-- Where each (rule, subject) stands: consecutive evaluations out of limits and within
-- the clear value, and the newest orbit evaluated.
CREATE TABLE alert_track (
  rule          TEXT NOT NULL,
  subject       TEXT NOT NULL,
  backfill      INTEGER NOT NULL,
  breach_streak INTEGER NOT NULL,
  clear_streak  INTEGER NOT NULL,
  last_orbit    INTEGER,
  PRIMARY KEY (rule, subject, backfill)
) WITHOUT ROWID;

CREATE TABLE alert_outbox (
  id              INTEGER PRIMARY KEY,
  event_id        INTEGER NOT NULL REFERENCES alert_event (id),
  url             TEXT NOT NULL,
  idempotency_key TEXT NOT NULL,
  state           TEXT NOT NULL CHECK (state IN ('pending', 'delivered', 'expired')),
  attempts        INTEGER NOT NULL DEFAULT 0,
  created_at      REAL NOT NULL,          -- unix seconds
  next_attempt_at REAL NOT NULL,
  last_error      TEXT,
  delivered_at    TEXT,
  UNIQUE (url, idempotency_key)
);
CREATE INDEX alert_outbox_pending ON alert_outbox (state, url, id);

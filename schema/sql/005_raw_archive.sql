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

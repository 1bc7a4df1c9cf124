-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 7: claiming a job reads one index entry.
--
-- A claim takes the oldest queued job (ORDER BY queued_at, orbit). With an index on
-- state alone, SQLite read every queued job and sorted them for each claim: a year's
-- reprocessing (5 500 jobs queued at once) did 15 million row reads in its claims.
-- This index is in the claim's order, and serves every lookup by state as the old
-- one did.
CREATE INDEX IF NOT EXISTS job_claim ON job (state, queued_at, orbit);
DROP INDEX IF EXISTS job_state;

-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 9: a running job is leased to the process that claimed it.
--
-- Job workers may run in several processes on several hosts (staracc worker). A
-- claim writes who holds the job and until when; the holder renews the lease while
-- it runs (a heartbeat), and a job whose lease ran out, its worker gone, is claimed
-- again by another. The claim's run number (runs) fences the result: a worker that
-- lost its lease cannot store over the run that took the job from it.
ALTER TABLE job ADD COLUMN leased_by TEXT;    -- host:pid:start of the claiming process
ALTER TABLE job ADD COLUMN lease_until REAL;  -- unix seconds
CREATE INDEX job_lease ON job (state, lease_until);

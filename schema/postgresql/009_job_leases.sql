-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 9: a running job is leased to the process that claimed it
-- (schema/sql/009_job_leases.sql says why).
ALTER TABLE job ADD COLUMN leased_by text, ADD COLUMN lease_until double precision;
CREATE INDEX job_lease ON job (state, lease_until);

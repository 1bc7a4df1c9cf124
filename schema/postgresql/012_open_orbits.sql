-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 12: the open orbits, found in one index (schema/sql/012_open_orbits.sql
-- says why).
CREATE INDEX orbit_open ON orbit (mission_id, start) WHERE complete = 0;

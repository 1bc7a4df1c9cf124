-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 12: the open orbits, found in one index.
--
-- An orbit is closed once its nominal end has passed by the clock, without waiting for
-- the next orbit (docs/store.md, "Closing the newest orbit"). Each scheduling round
-- looks for the open orbits whose end has passed; this index holds only the open ones,
-- a handful, where the orbit table holds every orbit of a decade.
CREATE INDEX orbit_open ON orbit (mission_id, start) WHERE complete = 0;

-- SPDX-License-Identifier: Apache-2.0
-- StarAcc store, version 6: an orbit ends at most 1.25 nominal periods after its start
-- (METHODS §5), where it once ran on to the next orbit received, 16 hours later
-- after a reception gap.

-- Every orbit is found again at the next refresh, under the new rule: the refresh
-- reads the commit log from the start. An orbit whose end moves is changed, and its
-- job runs again once it has settled; the others stay as they are.
DELETE FROM meta WHERE key = 'orbits_seq';

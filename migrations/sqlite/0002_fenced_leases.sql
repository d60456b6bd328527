-- Fenced leases: a claim is fenced by (lease_owner, attempts); `lost_leases` counts
-- the attempts that ended with an expired lease (a crash), which `--max-attempts` bounds; a
-- graceful stop gives its attempt back (it does not count). Claims look up by runner.
ALTER TABLE campaigns ADD COLUMN lost_leases INTEGER NOT NULL DEFAULT 0;
CREATE INDEX campaigns_runner_status_id ON campaigns (runner, status, id);

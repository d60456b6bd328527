-- Maintenance limits: the limit that ended a campaign, JSON text
-- ({"name", "value", "threshold", "profile", "distance_m", "step"}); NULL when it ran to its
-- distance, was cancelled or failed. `end_reason` is derived from status and this column.
ALTER TABLE campaigns ADD COLUMN end_limit TEXT;

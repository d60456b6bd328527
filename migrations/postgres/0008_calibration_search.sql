-- A calibration of more than wear.scale searches over campaigns: `search` is NULL for
-- a one-campaign calibration, else 'searching' while the search may queue more trials, 'done',
-- 'cancelled', or 'failed: REASON'. The search itself is recomputed from the finished trials.
ALTER TABLE calibrations ADD COLUMN search TEXT;

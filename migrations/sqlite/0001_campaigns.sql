-- Campaign queue and results of the railwear service (src/store). Times are Unix seconds (REAL).
CREATE TABLE campaigns (
    id                INTEGER PRIMARY KEY AUTOINCREMENT,
    runner            TEXT    NOT NULL,
    spec              TEXT    NOT NULL,              -- normalised spec, JSON text
    status            TEXT    NOT NULL DEFAULT 'queued'
                      CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    total_distance_m  REAL    NOT NULL,
    -- resume state, written in the same transaction as each step row
    last_step         INTEGER,                       -- NULL: no step committed yet
    distance_done_m   REAL    NOT NULL DEFAULT 0,
    checkpoint        TEXT,                          -- runner checkpoint after last_step, JSON text
    run_seconds       REAL    NOT NULL DEFAULT 0,    -- computing time summed over committed steps
    -- progress, written at most about once a second
    progress          REAL    NOT NULL DEFAULT 0,    -- fraction 0..1
    eta_s             REAL,
    progress_at       REAL,
    -- timings
    created_at        REAL    NOT NULL,
    started_at        REAL,
    finished_at       REAL,
    error             TEXT,
    -- lease
    lease_owner       TEXT,
    lease_expires_at  REAL,
    attempts          INTEGER NOT NULL DEFAULT 0,
    cancel_requested  INTEGER NOT NULL DEFAULT 0
);
CREATE INDEX campaigns_status_id ON campaigns (status, id);

CREATE TABLE steps (
    campaign_id       INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
    step              INTEGER NOT NULL,
    distance_m        REAL    NOT NULL,
    metrics           TEXT    NOT NULL,              -- history entry, JSON text
    profiles          TEXT    NOT NULL,              -- {"name": Profile, ...}, JSON text
    wear_distribution TEXT    NOT NULL,              -- JSON text
    step_seconds      REAL    NOT NULL,
    committed_at      REAL    NOT NULL,
    PRIMARY KEY (campaign_id, step)
);

-- Campaign queue and results of the railwear service on PostgreSQL (src/store/postgres.rs).
-- The same columns as the SQLite schema (migrations/sqlite/); times are Unix seconds
-- (double precision, the server's clock); JSON columns are text, stored and returned verbatim
-- (jsonb would reorder keys and the results must stay byte-identical).
CREATE TABLE campaigns (
    id                BIGSERIAL PRIMARY KEY,
    runner            TEXT             NOT NULL,
    spec              TEXT             NOT NULL,
    status            TEXT             NOT NULL DEFAULT 'queued'
                      CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
    total_distance_m  DOUBLE PRECISION NOT NULL,
    last_step         BIGINT,
    distance_done_m   DOUBLE PRECISION NOT NULL DEFAULT 0,
    checkpoint        TEXT,
    run_seconds       DOUBLE PRECISION NOT NULL DEFAULT 0,
    progress          DOUBLE PRECISION NOT NULL DEFAULT 0,
    eta_s             DOUBLE PRECISION,
    progress_at       DOUBLE PRECISION,
    created_at        DOUBLE PRECISION NOT NULL,
    started_at        DOUBLE PRECISION,
    finished_at       DOUBLE PRECISION,
    error             TEXT,
    -- lease, fenced by (lease_owner, attempts): one owner name per claim
    lease_owner       TEXT,
    lease_expires_at  DOUBLE PRECISION,
    attempts          BIGINT           NOT NULL DEFAULT 0,
    lost_leases       BIGINT           NOT NULL DEFAULT 0,
    cancel_requested  BOOLEAN          NOT NULL DEFAULT FALSE
);
CREATE INDEX campaigns_status_id ON campaigns (status, id);
CREATE INDEX campaigns_runner_status_id ON campaigns (runner, status, id);

CREATE TABLE steps (
    campaign_id       BIGINT           NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
    step              BIGINT           NOT NULL,
    distance_m        DOUBLE PRECISION NOT NULL,
    metrics           TEXT             NOT NULL,
    profiles          TEXT             NOT NULL,
    wear_distribution TEXT             NOT NULL,
    step_seconds      DOUBLE PRECISION NOT NULL,
    committed_at      DOUBLE PRECISION NOT NULL,
    PRIMARY KEY (campaign_id, step)
);

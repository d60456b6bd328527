-- Measurement sets: what a wheel shop measured on worn wheels. `body` is the checked
-- set as JSON text (name, records with their values, the metrics measured on a profile and the
-- profile's points; src/store/measurements.rs), `records` its record count.
CREATE TABLE measurement_sets (
    id          BIGSERIAL PRIMARY KEY,
    name        TEXT             NOT NULL,
    records     BIGINT           NOT NULL,
    body        TEXT             NOT NULL,
    created_at  DOUBLE PRECISION NOT NULL
);

-- Measurement sets: what a wheel shop measured on worn wheels. `body` is the checked
-- set as JSON text (name, records with their values, the metrics measured on a profile and the
-- profile's points; src/store/measurements.rs), `records` its record count.
CREATE TABLE measurement_sets (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    name        TEXT    NOT NULL,
    records     INTEGER NOT NULL,
    body        TEXT    NOT NULL,
    created_at  REAL    NOT NULL
);

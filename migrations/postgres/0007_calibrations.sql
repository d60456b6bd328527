-- Calibrations: a fit of the model to a measurement set. `request` is the checked
-- request as JSON text (the base spec, the measurement set itself, the parameter and its range,
-- the uncertainties); its campaigns are ordinary campaign rows that name it (`calibration_id`),
-- claimed, leased, resumed, cancelled and deleted like any campaign. The result is read from
-- their stored histories, so a calibration has no state of its own to lose.
CREATE TABLE calibrations (
    id          BIGSERIAL PRIMARY KEY,
    name        TEXT    NOT NULL,
    request     TEXT    NOT NULL,
    created_at  DOUBLE PRECISION NOT NULL
);
ALTER TABLE campaigns ADD COLUMN calibration_id BIGINT REFERENCES calibrations (id);
CREATE INDEX campaigns_calibration ON campaigns (calibration_id);

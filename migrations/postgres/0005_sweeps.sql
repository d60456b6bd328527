-- Parameter studies: a sweep is a named set of ordinary campaigns that differ in the
-- varied fields. `paths` is the JSON list of the varied paths as submitted, `vary` the whole
-- `vary` array (paths, values, labels), JSON text. Each member is a campaign row that names its
-- sweep, its member index and its varied values ({"values": {PATH: VALUE}, "labels": {…}}).
-- A member deleted on its own leaves the sweep; deleting the sweep deletes its members.
CREATE TABLE sweeps (
    id          BIGSERIAL PRIMARY KEY,
    name        TEXT             NOT NULL,
    mode        TEXT             NOT NULL CHECK (mode IN ('grid', 'zip')),
    paths       TEXT             NOT NULL,
    vary        TEXT             NOT NULL,
    members     BIGINT           NOT NULL,
    created_at  DOUBLE PRECISION NOT NULL
);
ALTER TABLE campaigns ADD COLUMN sweep_id BIGINT REFERENCES sweeps (id);
ALTER TABLE campaigns ADD COLUMN sweep_member BIGINT;
ALTER TABLE campaigns ADD COLUMN sweep_values TEXT;
CREATE INDEX campaigns_sweep ON campaigns (sweep_id, sweep_member);

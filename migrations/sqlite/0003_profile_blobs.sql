-- Profiles stored once per campaign. A step names its profiles by content hash
-- (SHA-256 of the profile's JSON text) in step_profile_refs, in order; each distinct text is
-- stored once in profile_blobs (an unchanged rail, or left = right, costs a hash per step, not
-- another copy). New step rows leave steps.profiles empty; rows written before this migration
-- keep their profiles there and are read as they are.
CREATE TABLE profile_blobs (
    campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
    sha256      TEXT    NOT NULL,
    body        TEXT    NOT NULL,
    PRIMARY KEY (campaign_id, sha256)
);
CREATE TABLE step_profile_refs (
    campaign_id INTEGER NOT NULL,
    step        INTEGER NOT NULL,
    ord         INTEGER NOT NULL,
    name        TEXT    NOT NULL,
    sha256      TEXT    NOT NULL,
    PRIMARY KEY (campaign_id, step, ord),
    FOREIGN KEY (campaign_id, step) REFERENCES steps (campaign_id, step) ON DELETE CASCADE
);

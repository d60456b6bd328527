-- Notes stored once (src/store/notes.rs): each note of a campaign's profiles once, as
-- a linked list keyed by the hash chain of the notes up to it; a stored profile names the chain
-- hash of its last note instead of carrying the whole (ever-growing) array.
CREATE TABLE profile_notes (
    campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
    chain       TEXT    NOT NULL,
    prev        TEXT,
    note        TEXT    NOT NULL,
    PRIMARY KEY (campaign_id, chain)
);

//! Migrations whose comments, not statements, differ from a text that databases have applied.
//!
//! sqlx records each applied migration's SHA-384 and refuses to start when a file's checksum no
//! longer matches (`VersionMismatch`). For the migrations listed here, the recorded checksum of
//! the other text is replaced by the file's before the migrator runs, so such a database opens
//! as it is. Any other mismatch is still refused.

use sqlx::migrate::Migrator;

/// (version, SHA-384 in hex) of the other applied text of each listed SQLite migration.
pub const SQLITE: &[(i64, &str)] = &[
    (
        2,
        "16ff5d8a9274595f8ff694f951e111349c8ca2eddd6b93c80dbe7c1852bb55fc16baab92087d10da28283af8ae6ad175",
    ),
    (
        3,
        "ce7ddcc11b7f8a9b718bed1eaf33b6721a1997b187166b5db8f0a31b9b8e25f63815f197eacaa4a029ade493c4bd90e6",
    ),
    (
        4,
        "21f2d03fb95a6828f19fc711bb128bf0251975860def12d565878fdf79d7418bd379f991b6849e3337d49d1708b1ac7e",
    ),
    (
        5,
        "6b8ace3ebbb13960de0e2f001aac624cc7ee0c9c56f230a97114c8f5ef4eac0156487aed72bf848b06227f01d230bde0",
    ),
    (
        6,
        "45a9ea41b34c36f001678d7c10d6f82aa4867f24e383c59225e0658932860e54c8b3a8ba4c384f0ecd4756c705427d16",
    ),
    (
        7,
        "40f057bdf7c3ccb541f4a28a73c68e128047dd26f35409b2531a7fac7fe49e1f0b2663368d65bc4cc6902870af501811",
    ),
    (
        8,
        "638913e09777623cb58b26ee336425c9b31073163ecba9e0f6b0092aec9314d7164ee04a454b32be8735bf0ed0a24ce3",
    ),
];

/// (version, SHA-384 in hex) of the other applied text of each listed PostgreSQL migration.
pub const POSTGRES: &[(i64, &str)] = &[
    (
        2,
        "9b8f301eb305f0eeb1ad6d1abd6e4b617a2800b82e71c524e411b58ccb48a6bd262d67817bfa11e461cc88f8a3a8a1c1",
    ),
    (
        3,
        "04a352faf9d5981ef5490bfb767ccd7db6488c06128d987d681e7e76f536e0f7c88b91dea49a9d482a538ead8091c410",
    ),
    (
        4,
        "6b8ace3ebbb13960de0e2f001aac624cc7ee0c9c56f230a97114c8f5ef4eac0156487aed72bf848b06227f01d230bde0",
    ),
    (
        5,
        "e599d8c0780d0ac384ce5a0478766b202755a34da7b6f14261606da1dac58a606df9930cb812acd8e028732b4d7683be",
    ),
    (
        6,
        "6e0af0870da2e9795a79625032e0dd5196b60376789e2c43cfe334b7850598d79ceca25f92c2b9e57b9bf9068868c99e",
    ),
    (
        7,
        "1f570d841a5ff77c4a7d5673d91116753c7487a125295065fbc9aacb5486729f7fc6cdc19a361831b82ee9dc05f6d232",
    ),
];

/// The (version, recorded checksum, file checksum) updates for `list` and `migrator`.
pub fn updates(list: &[(i64, &str)], migrator: &Migrator) -> Vec<(i64, Vec<u8>, Vec<u8>)> {
    list.iter()
        .filter_map(|&(version, hex)| {
            let file = migrator.iter().find(|m| m.version == version)?;
            Some((version, decode(hex), file.checksum.to_vec()))
        })
        .collect()
}

fn decode(hex: &str) -> Vec<u8> {
    (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).expect("the list holds hex digests"))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every listed digest is a SHA-384 (48 bytes) of a migration the files have, and none is the
    /// file's own checksum (that would make the entry do nothing).
    #[test]
    fn the_lists_name_migrations_with_other_texts() {
        for (list, migrator) in [
            (SQLITE, sqlx::migrate!("./migrations/sqlite")),
            (POSTGRES, sqlx::migrate!("./migrations/postgres")),
        ] {
            let u = updates(list, &migrator);
            assert_eq!(u.len(), list.len());
            for (v, old, new) in u {
                assert_eq!(old.len(), 48, "version {v}");
                assert_ne!(old, new, "version {v}");
            }
        }
    }
}

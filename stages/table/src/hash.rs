//! Content hashes (BLAKE3, hex) used for provenance and for the orchestrator's
//! make-style change detection. BLAKE3 because it is fast enough that hashing
//! a cohort's inputs costs less than reading them, and collision-resistant so
//! a changed file can never pass as unchanged.

use std::io::Read;
use std::path::Path;

use crate::TableError;

/// Hex BLAKE3 of a byte slice.
pub fn hash_bytes(bytes: &[u8]) -> String {
    blake3::hash(bytes).to_hex().to_string()
}

/// Hex BLAKE3 of a file's content, streamed (memory bounded).
pub fn hash_file(path: &Path) -> Result<String, TableError> {
    let mut file = std::fs::File::open(path).map_err(|e| TableError::io(path, e))?;
    let mut hasher = blake3::Hasher::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buf).map_err(|e| TableError::io(path, e))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hasher.finalize().to_hex().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_and_bytes_agree_and_differ_on_change() {
        let dir = std::env::temp_dir().join(format!("stance-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.bin");
        let data: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
        std::fs::write(&p, &data).unwrap();
        assert_eq!(hash_file(&p).unwrap(), hash_bytes(&data));
        let mut changed = data.clone();
        changed[123_456] ^= 1;
        assert_ne!(hash_bytes(&changed), hash_bytes(&data));
        // Known-answer: BLAKE3 of the empty input.
        assert_eq!(hash_bytes(b""), "af1349b9f5f9a1a6a0404dea36dcc9499bcb25c9adc112b7cc9a93cae41f3262");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

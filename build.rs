//! Fingerprints the code that decides what a run records, so that the cache key changes
//! by itself whenever that code (or a dependency version) changes. The report code is
//! deliberately left out: reports are always regenerated from the recorded file.

use sha2::{Digest, Sha256};
use std::path::Path;

const ENGINE_FILES: &[&str] = &[
    "Cargo.lock",
    "src/model.rs",
    "src/integrate",
    "src/indicators",
    "src/classify.rs",
    "src/grid.rs",
    "src/melnikov.rs",
    "src/record",
];

fn add(hasher: &mut Sha256, path: &Path) {
    println!("cargo:rerun-if-changed={}", path.display());
    if path.is_dir() {
        let mut entries: Vec<_> = std::fs::read_dir(path)
            .expect("read engine source folder")
            .map(|e| e.expect("read engine source entry").path())
            .collect();
        entries.sort();
        for e in entries {
            add(hasher, &e);
        }
    } else if let Ok(bytes) = std::fs::read(path) {
        // Normalise line endings so a checkout with CRLF gets the same key, and leave out
        // whole-line comments in Rust sources so that editing documentation does not
        // invalidate results.
        let text = String::from_utf8_lossy(&bytes).replace("\r\n", "\n");
        let text: String = if path.extension().is_some_and(|e| e == "rs") {
            text.lines()
                .filter(|l| !l.trim_start().starts_with("//"))
                .map(|l| format!("{l}\n"))
                .collect()
        } else {
            text
        };
        hasher.update(path.to_string_lossy().replace('\\', "/").as_bytes());
        hasher.update([0]);
        hasher.update(text.as_bytes());
        hasher.update([0]);
    }
}

fn main() {
    let mut hasher = Sha256::new();
    for f in ENGINE_FILES {
        add(&mut hasher, Path::new(f));
    }
    let digest = hasher.finalize();
    let hex: String = digest.iter().take(8).map(|b| format!("{b:02x}")).collect();
    println!("cargo:rustc-env=STICKSLIP_ENGINE_FINGERPRINT={hex}");
}

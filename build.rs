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

/// What the kinds beside the map (friction, orbit, portrait) compute and record with, on
/// top of the map's engine: a change here re-keys them and leaves the maps' keys alone.
const FIGURE_FILES: &[&str] = &["src/experiment"];

fn fingerprint(files: &[&str]) -> String {
    let mut hasher = Sha256::new();
    for f in files {
        add(&mut hasher, Path::new(f));
    }
    let digest = hasher.finalize();
    digest.iter().take(8).map(|b| format!("{b:02x}")).collect()
}

fn main() {
    println!(
        "cargo:rustc-env=STICKSLIP_ENGINE_FINGERPRINT={}",
        fingerprint(ENGINE_FILES)
    );
    let figure: Vec<&str> = ENGINE_FILES.iter().chain(FIGURE_FILES).copied().collect();
    println!(
        "cargo:rustc-env=STICKSLIP_FIGURE_FINGERPRINT={}",
        fingerprint(&figure)
    );
}

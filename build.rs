//! Fingerprints the code that decides what a run records, so that the cache key changes
//! by itself whenever that code, or a crate it runs, changes. The report code and the CLI
//! are left out on purpose: reports are always regenerated from the recorded file. What
//! the fingerprint takes from `Cargo.lock` is in `build/fingerprint.rs`.

#[path = "build/fingerprint.rs"]
mod fingerprint;

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// Every file under `path`, sorted, with a rerun line for each.
fn files(path: &Path, out: &mut Vec<PathBuf>) {
    println!("cargo:rerun-if-changed={}", path.display());
    if path.is_dir() {
        let mut entries: Vec<_> = std::fs::read_dir(path)
            .expect("read engine source folder")
            .map(|e| e.expect("read engine source entry").path())
            .collect();
        entries.sort();
        for e in entries {
            files(&e, out);
        }
    } else if path.exists() {
        out.push(path.to_path_buf());
    }
}

fn fingerprint(roots: &[&str], lock: &str, manifest: &str) -> String {
    let mut paths = Vec::new();
    for r in roots {
        files(Path::new(r), &mut paths);
    }
    let mut hasher = Sha256::new();
    let mut sources = Vec::new();
    for path in &paths {
        let bytes = std::fs::read(path).expect("read engine source");
        let text = String::from_utf8_lossy(&bytes);
        let text = if path.extension().is_some_and(|e| e == "rs") {
            fingerprint::normalise_source(&text)
        } else {
            text.replace("\r\n", "\n")
        };
        hasher.update(path.to_string_lossy().replace('\\', "/").as_bytes());
        hasher.update([0]);
        hasher.update(text.as_bytes());
        hasher.update([0]);
        sources.push(text);
    }
    hasher.update(b"Cargo.lock (runtime closure of the engine)\0");
    hasher.update(fingerprint::locked_runtime(lock, manifest, &sources).as_bytes());
    let digest = hasher.finalize();
    digest.iter().take(8).map(|b| format!("{b:02x}")).collect()
}

fn main() {
    println!("cargo:rerun-if-changed=Cargo.lock");
    println!("cargo:rerun-if-changed=Cargo.toml");
    println!("cargo:rerun-if-changed=build/fingerprint.rs");
    let lock = std::fs::read_to_string("Cargo.lock").expect("read Cargo.lock");
    let manifest = std::fs::read_to_string("Cargo.toml").expect("read Cargo.toml");
    println!(
        "cargo:rustc-env=STICKSLIP_ENGINE_FINGERPRINT={}",
        fingerprint(fingerprint::ENGINE_FILES, &lock, &manifest)
    );
    let figure: Vec<&str> = fingerprint::ENGINE_FILES
        .iter()
        .chain(fingerprint::FIGURE_FILES)
        .copied()
        .collect();
    println!(
        "cargo:rustc-env=STICKSLIP_FIGURE_FINGERPRINT={}",
        fingerprint(&figure, &lock, &manifest)
    );
}

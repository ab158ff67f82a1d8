//! The engine fingerprint takes from the lock file only what the engine runs: a new
//! dev-dependency (or a crate only the reports use) leaves every key alone, a new version
//! of a crate the engine links changes it.

#[path = "../../build/fingerprint.rs"]
#[allow(dead_code)]
mod key;

use key::*;
use std::path::Path;

fn root(p: &str) -> std::path::PathBuf {
    crate::common::root().join(p)
}

fn read(p: &str) -> String {
    std::fs::read_to_string(root(p)).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// Every file under `p` (or `p` itself when it is a file).
fn files_under(p: &Path) -> Vec<std::path::PathBuf> {
    if !p.is_dir() {
        return vec![p.to_path_buf()];
    }
    std::fs::read_dir(p)
        .unwrap()
        .flat_map(|e| files_under(&e.unwrap().path()))
        .collect()
}

fn sources(dirs: &[&str]) -> Vec<String> {
    dirs.iter()
        .flat_map(|d| files_under(&root(d)))
        .map(|f| normalise_source(&std::fs::read_to_string(f).unwrap()))
        .collect()
}

fn names(locked: &str) -> Vec<&str> {
    locked
        .lines()
        .map(|l| l.split(' ').next().unwrap())
        .collect()
}

/// The lock with a test-only dependency `itoa` added to the test package (tests/it), as
/// `cargo add --dev` writes it there; the crate's own manifest does not change.
fn with_dev_dependency(lock: &str, manifest: &str) -> (String, String) {
    let entry = "name = \"stickslip-it\"\nversion = \"0.1.0\"\ndependencies = [\n";
    assert!(lock.contains(entry), "the test package is in the lock");
    let lock = lock.replacen(entry, &format!("{entry} \"itoa\",\n"), 1)
        + "\n[[package]]\nname = \"itoa\"\nversion = \"1.0.15\"\nsource = \"registry+https://github.com/rust-lang/crates.io-index\"\nchecksum = \"4a5f13b858c8d314ee3e8f639011f7ccefe71f97f96e50151fb991f267928e2c\"\n";
    (lock, manifest.to_string())
}

#[test]
fn the_key_takes_the_runtime_closure_of_the_engine_and_nothing_else() {
    let (lock, manifest) = (read("Cargo.lock"), read("Cargo.toml"));
    let src = sources(ENGINE_FILES);
    let locked = locked_runtime(&lock, &manifest, &src);
    let n = names(&locked);
    for runtime in ["libm", "mcap", "zstd-sys", "serde_json", "rand_chacha"] {
        assert!(n.contains(&runtime), "{runtime} missing from {n:?}");
    }
    for outside in [
        "proptest",
        "jsonschema",
        "tempfile",
        "clap",
        "indicatif",
        "csv",
        // The manifest code computes the key with sha2, so sha2 is in: a new version of it
        // re-keys, as it should.
        "humantime",
    ] {
        assert!(
            !n.contains(&outside),
            "{outside} is not run by the engine: {n:?}"
        );
    }

    // A dev-dependency leaves it unchanged (it would not if the whole lock were hashed).
    let (lock2, manifest2) = with_dev_dependency(&lock, &manifest);
    assert_ne!(lock2, lock);
    assert_eq!(locked_runtime(&lock2, &manifest2, &src), locked);

    // A new version of a crate the engine runs changes it.
    let i = lock
        .find("name = \"libm\"\nversion = \"")
        .expect("libm in the lock");
    let start = i + "name = \"libm\"\nversion = \"".len();
    let end = start + lock[start..].find('"').unwrap();
    let bumped = format!("{}9.9.9{}", &lock[..start], &lock[end..]);
    assert_ne!(locked_runtime(&bumped, &manifest, &src), locked);
    // ... and so does a crate deep in the closure (zstd's C library).
    let bumped = lock.replacen(
        "name = \"zstd-sys\"\nversion = \"",
        "name = \"zstd-sys\"\nversion = \"0.0.0-",
        1,
    );
    assert_ne!(locked_runtime(&bumped, &manifest, &src), locked);
}

#[test]
fn a_crate_only_the_reports_use_is_not_in_the_key() {
    let (lock, manifest) = (read("Cargo.lock"), read("Cargo.toml"));
    // csv writes map.csv only; indicatif draws the progress bar.
    let with_report_files = sources(&["src/report", "src/run"]);
    let roots = used_by(&normal_dependencies(&manifest), &with_report_files);
    assert!(
        roots.contains("csv") && roots.contains("indicatif"),
        "{roots:?}"
    );
    let engine = locked_runtime(&lock, &manifest, &sources(ENGINE_FILES));
    assert!(!names(&engine).contains(&"csv"));
    assert!(normal_dependencies(&manifest).contains("csv"));
    assert!(!normal_dependencies(&manifest).contains("proptest"));
}

#[test]
fn a_comment_does_not_re_key() {
    assert_eq!(
        normalise_source("let a = 1;\r\n    // why\nlet b = 2;\n"),
        normalise_source("let a = 1;\nlet b = 2;\n")
    );
}

/// What a record holds is decided inside its key. No source outside `ENGINE_FILES` and
/// `FIGURE_FILES` makes a verdict (`classify_batch`), sets the indicator values it carries
/// or replays a trajectory for the record (`trace_batch`); and none outside the map's own
/// `ENGINE_FILES` (the kinds' files do not key a map) prepares indicators or picks the points
/// a record traces, but a kind's own computations (`src/experiment`, `src/basin`), which do
/// so for its record under its key. So a change to any of them re-keys every record it shapes.
#[test]
fn no_file_outside_the_key_decides_a_record() {
    let files: Vec<_> = files_under(&root("src"))
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "rs"))
        .collect();
    let under = |lists: &[&[&str]], f: &std::path::Path| {
        lists
            .iter()
            .flat_map(|l| l.iter())
            .any(|k| f.starts_with(root(k)))
    };
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("run/figure.rs") && !under(&[ENGINE_FILES, FIGURE_FILES], f)),
        "src/run is outside the key"
    );
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("kinds/orbit.rs") && !under(&[ENGINE_FILES], f)),
        "the kinds' modules are outside the map's key"
    );
    let rules: [(&[&[&str]], &[&str]); 2] = [
        (
            &[ENGINE_FILES, FIGURE_FILES],
            &["classify_batch(", ".indicators = ", "trace_batch("],
        ),
        // A kind's own computations may prepare indicators for its record, under its key.
        (
            &[ENGINE_FILES, &["src/experiment", "src/basin"]],
            &["Prepared::new(", "recorded_points("],
        ),
    ];
    for f in &files {
        let text = normalise_source(&std::fs::read_to_string(f).unwrap());
        for (keyed, calls) in rules {
            if under(keyed, f) {
                continue;
            }
            for call in calls {
                assert!(
                    !text.contains(call),
                    "{} calls {call:?} outside the files that key the records it shapes: move it into them",
                    f.display()
                );
            }
        }
    }
}

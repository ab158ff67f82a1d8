//! The engine fingerprint, as pure functions over file texts: `build.rs` feeds it the
//! engine's sources and the lock file, and the tests feed it variants of them (a new
//! dev-dependency must not change it, a new version of a runtime crate must).
//!
//! What decides a record is the engine's own code and the crates that code calls, with
//! everything those crates link in. So from `Cargo.lock` the fingerprint takes only the
//! dependency closure of the `[dependencies]` that the engine's sources name (`libm::`,
//! `mcap::`, ...), each as name, version and checksum: a crate used only by the reports
//! or the CLI, a dev-dependency or a build-dependency of this package leaves every key
//! alone. (The lock file does not tell a crate's own build-dependencies from its other
//! ones, so build tools of runtime crates stay in: `cc` compiles zstd's C code, which
//! writes every record.)

use std::collections::{BTreeMap, BTreeSet};

/// The engine of a map: the numerics, the record writer, the manifest code that turns a
/// config into the problem the numerics solve (`Config::problem`, `Dynamics::problem`, a
/// sweep's values and the parameter each one sets), beside its checks and messages, and
/// the map's own kind (`kinds/map/`: a batch's verdicts, the traced points, its record and
/// what its verify replays).
pub const ENGINE_FILES: &[&str] = &[
    "src/manifest",
    "src/model.rs",
    "src/real.rs",
    "src/attractor.rs",
    "src/integrate",
    "src/indicators",
    "src/classify.rs",
    "src/replay.rs",
    "src/grid.rs",
    "src/melnikov.rs",
    "src/record",
    "src/kinds/map",
];

/// What the kinds beside the map (friction, orbit, portrait, basin) compute and record
/// with, on top of the map's engine: a change here re-keys them and leaves the maps' keys
/// alone.
pub const FIGURE_FILES: &[&str] = &["src/experiment", "src/kinds", "src/basin"];

/// One `[[package]]` of a lock file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LockedPackage {
    pub name: String,
    pub version: String,
    pub checksum: String,
    /// As the lock writes them: `name` or `name version` (or `name version (source)`).
    pub dependencies: Vec<String>,
}

fn unquote(s: &str) -> &str {
    s.trim().trim_end_matches(',').trim().trim_matches('"')
}

/// The packages of a `Cargo.lock` (format version 3 or 4).
pub fn parse_lock(text: &str) -> Vec<LockedPackage> {
    let mut out = Vec::new();
    let mut cur: Option<LockedPackage> = None;
    let mut in_deps = false;
    for line in text.lines() {
        let line = line.trim();
        if line == "[[package]]" {
            out.extend(cur.take());
            cur = Some(LockedPackage {
                name: String::new(),
                version: String::new(),
                checksum: String::new(),
                dependencies: Vec::new(),
            });
            in_deps = false;
            continue;
        }
        let Some(p) = cur.as_mut() else { continue };
        if in_deps {
            if line.starts_with(']') {
                in_deps = false;
            } else if !line.is_empty() {
                p.dependencies.push(unquote(line).to_string());
            }
            continue;
        }
        if let Some((k, v)) = line.split_once('=') {
            match k.trim() {
                "name" => p.name = unquote(v).to_string(),
                "version" => p.version = unquote(v).to_string(),
                "checksum" => p.checksum = unquote(v).to_string(),
                "dependencies" => {
                    let v = v.trim();
                    if v.starts_with('[') && v.ends_with(']') {
                        let inner = &v[1..v.len() - 1];
                        p.dependencies.extend(
                            inner
                                .split(',')
                                .map(unquote)
                                .filter(|d| !d.is_empty())
                                .map(String::from),
                        );
                    } else {
                        in_deps = true;
                    }
                }
                _ => {}
            }
        }
    }
    out.extend(cur);
    out
}

/// The names of the `[dependencies]` table of a `Cargo.toml` (not dev- or
/// build-dependencies, not target-specific tables).
pub fn normal_dependencies(manifest: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut in_table = false;
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_table = line == "[dependencies]";
            continue;
        }
        if in_table && !line.starts_with('#') {
            if let Some((k, _)) = line.split_once('=') {
                let k = k.trim().split('.').next().unwrap_or("").trim();
                if !k.is_empty() {
                    out.insert(k.to_string());
                }
            }
        }
    }
    out
}

/// The direct dependencies that `sources` call by path (`name::`, with `-` as `_`).
pub fn used_by(deps: &BTreeSet<String>, sources: &[String]) -> BTreeSet<String> {
    deps.iter()
        .filter(|d| {
            let path = format!("{}::", d.replace('-', "_"));
            sources.iter().any(|s| {
                s.match_indices(&path).any(|(i, _)| {
                    // A whole name: not the tail of a longer identifier (`serde::` in
                    // `my_serde::`), nor a module of this crate (`crate::mcap::`).
                    let before = s[..i].chars().next_back();
                    !before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':')
                })
            })
        })
        .cloned()
        .collect()
}

/// The lock entries (`name version checksum`, sorted) of `roots` and everything they
/// depend on, as the lock resolves it.
pub fn closure(lock: &[LockedPackage], roots: &BTreeSet<String>) -> Vec<String> {
    let mut by_name: BTreeMap<&str, Vec<&LockedPackage>> = BTreeMap::new();
    for p in lock {
        by_name.entry(p.name.as_str()).or_default().push(p);
    }
    let find = |dep: &str| -> Option<&LockedPackage> {
        let mut it = dep.split_whitespace();
        let name = it.next()?;
        let version = it.next();
        let cands = by_name.get(name)?;
        match version {
            Some(v) => cands.iter().find(|p| p.version == v).copied(),
            None => cands.first().copied(),
        }
    };
    let mut seen: BTreeSet<(String, String)> = BTreeSet::new();
    let mut out = BTreeSet::new();
    let mut todo: Vec<&LockedPackage> = roots.iter().filter_map(|r| find(r)).collect();
    while let Some(p) = todo.pop() {
        if !seen.insert((p.name.clone(), p.version.clone())) {
            continue;
        }
        out.insert(format!("{} {} {}", p.name, p.version, p.checksum));
        todo.extend(p.dependencies.iter().filter_map(|d| find(d)));
    }
    out.into_iter().collect()
}

/// The text of the lock file that the fingerprint takes: one line per runtime package of
/// the engine.
pub fn locked_runtime(lock: &str, manifest: &str, sources: &[String]) -> String {
    let roots = used_by(&normal_dependencies(manifest), sources);
    closure(&parse_lock(lock), &roots)
        .into_iter()
        .map(|l| l + "\n")
        .collect()
}

/// A Rust source as the fingerprint sees it: line endings normalised and whole-line
/// comments left out, so that editing documentation does not re-key results.
pub fn normalise_source(text: &str) -> String {
    text.replace("\r\n", "\n")
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .map(|l| format!("{l}\n"))
        .collect()
}

//! `stickslip verify`: trust a result someone else computed by recomputing a sample of it.
//!
//! A record's CRCs, key and config catch damage, not a wrong result: a file rewritten with
//! every verdict flipped and valid CRCs passes them. Every point and every part of a kind
//! is deterministic, so a sample of them can be recomputed with this binary and compared
//! with what the file says, field by field and bit for bit (floats by their shortest
//! round-trip text, which differs whenever their bits do). The sample is drawn from a
//! seeded ChaCha8 stream; [`DEFAULT_SAMPLE`] points catch a map with 1% of its points
//! forged with probability at least 99%. The file is only read; what was checked goes to
//! `<file>.verify.json` ([`write_provenance`]).
//!
//! Every kind's files are checked by part ([`kind`]): a point of a map (and, for a traced
//! point, its trajectories), a sweep of an orbit diagram, a point of a portrait, a value of
//! a basin.

pub mod kind;

use super::noun;
use super::provenance::{self, environment, instrument, machine, utc};
pub use crate::experiment::difference::{diff_fields, diff_values, Difference};
use crate::record::{self, RecordError};
use rand_chacha::rand_core::{RngCore, SeedableRng};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

/// The smallest n with 1 - 0.99^n >= 0.99: a sample of this many points includes one of
/// the forged points of a file with 1% of them forged with probability at least 99%.
pub const DEFAULT_SAMPLE: usize = 459;
/// [`DEFAULT_SAMPLE`] as the CLI gives it to clap (a test checks that they agree).
pub const DEFAULT_SAMPLE_TEXT: &str = "459";

/// Differences listed per point or part; the rest are counted.
pub const LISTED_PER_UNIT: usize = 20;

#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a whole stickslip record ({source})", path.display())]
    Record {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
    #[error("{}: its key {recorded} is not the key of its config under this binary ({this}, engine {engine}): it was computed by another engine or its config was changed, so it cannot be checked bit for bit; recompute it with `stickslip run --force`", path.display())]
    Key {
        path: PathBuf,
        recorded: String,
        this: String,
        engine: String,
    },
    /// Recomputing the sample would take longer or more memory than a run may: the file
    /// asks for it, so it is refused before anything is integrated.
    #[error("{}: recomputing {n} {unit} of it is estimated at {seconds:.0} s and {gib:.1} GiB of memory (a run may take {max_seconds:.0} s and {max_gib:.0} GiB): its config (integration.t_end / integration.step) asks for more than this program checks", path.display())]
    TooCostly {
        path: PathBuf,
        n: usize,
        unit: &'static str,
        seconds: f64,
        gib: f64,
        max_seconds: f64,
        max_gib: f64,
    },
}

pub type Result<T, E = VerifyError> = std::result::Result<T, E>;

/// What checking a file found: its key, the engine, the unit, the units checked of how
/// many, the traces checked, and the differences.
pub type Found = (
    String,
    &'static str,
    &'static str,
    usize,
    usize,
    usize,
    Vec<Difference>,
);

/// Refuse to recompute `n` of `total` units whose whole costs `est` (every unit alike).
fn check_cost(
    path: &Path,
    est: super::Estimate,
    n: usize,
    total: usize,
    unit: &'static str,
) -> Result<()> {
    let seconds = est.seconds * n.min(total) as f64 / total.max(1) as f64;
    if seconds > super::LONG_RUN_SECONDS || est.memory_bytes > super::MAX_MEMORY_BYTES {
        let gib = |b: f64| b / (1u64 << 30) as f64;
        return Err(VerifyError::TooCostly {
            path: path.into(),
            n,
            unit,
            seconds,
            gib: gib(est.memory_bytes),
            max_seconds: super::LONG_RUN_SECONDS,
            max_gib: gib(super::MAX_MEMORY_BYTES),
        });
    }
    Ok(())
}

/// What a verify found.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub path: PathBuf,
    /// Hex sha256 of the file's bytes as read.
    pub sha256: String,
    /// The file's key and the engine that recomputed it.
    pub key: String,
    pub engine: &'static str,
    /// `points` for a map's file, `parts` for another kind's.
    pub unit: &'static str,
    /// Points or parts recomputed, of those the file holds.
    pub checked: usize,
    pub total: usize,
    /// Of the points checked, the recorded ones whose trajectories and section were
    /// replayed and compared too (map results files only).
    pub traced: usize,
    pub differences: Vec<Difference>,
    /// Differences found beyond the [`LISTED_PER_UNIT`] listed for their unit.
    pub unlisted: usize,
    pub sample: usize,
    pub seed: u64,
    pub seconds: f64,
}

impl Outcome {
    /// Points or parts with at least one difference.
    pub fn differing(&self) -> usize {
        let mut units: Vec<&str> = self.differences.iter().map(|d| d.unit.as_str()).collect();
        units.sort_unstable();
        units.dedup();
        units.len()
    }

    /// The line that says what agreed.
    pub fn summary(&self) -> String {
        let traced = match self.traced {
            0 => String::new(),
            n => format!(" ({n} of them recorded, with their trajectories and sections)"),
        };
        format!(
            "verified {} of the {} {} of {}{traced} bit for bit against this binary in {:.2} s (sample seed {})",
            self.checked,
            self.total,
            noun(self.total, self.unit),
            self.path.display(),
            self.seconds,
            self.seed
        )
    }

    /// One line per difference, then the count of those not listed.
    pub fn difference_lines(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .differences
            .iter()
            .map(|d| {
                format!(
                    "{}: `{}` is {} in the file, {} recomputed",
                    d.unit, d.field, d.recorded, d.recomputed
                )
            })
            .collect();
        if self.unlisted > 0 {
            let what = noun(self.unlisted, "differences");
            out.push(format!("... and {} more {what}", self.unlisted));
        }
        out
    }

    /// The sentence of a failed verify.
    pub fn failure(&self) -> String {
        let differing = self.differing();
        format!(
            "{}: {differing} of the {} {} checked {} from this binary's results",
            self.path.display(),
            self.checked,
            noun(self.checked, self.unit),
            if differing == 1 { "differs" } else { "differ" }
        )
    }
}

/// `n` distinct indices of `0..len` (all of them when `n >= len`), sorted, from a ChaCha8
/// stream seeded with `seed` (a partial Fisher-Yates shuffle).
pub fn sample(len: usize, n: usize, seed: u64) -> Vec<usize> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut all: Vec<usize> = (0..len).collect();
    let n = n.min(len);
    for k in 0..n {
        let pick = k + (rng.next_u64() % (len - k) as u64) as usize;
        all.swap(k, pick);
    }
    let mut out = all[..n].to_vec();
    out.sort_unstable();
    out
}

/// Refuse a file whose key is not its config's under this binary: it cannot be compared
/// bit for bit.
fn check_key(path: &Path, key: &str, this: String, engine: &str) -> Result<()> {
    if this != key {
        return Err(VerifyError::Key {
            path: path.into(),
            recorded: key.into(),
            this,
            engine: engine.into(),
        });
    }
    Ok(())
}

/// Verify `n` points or parts (drawn with `seed`) of the results or shard file at `path`.
/// With `progress`, a kind's recomputation draws a bar on a terminal.
pub fn verify(path: &Path, n: usize, seed: u64, progress: bool) -> Result<Outcome> {
    let start = Instant::now();
    let bytes = std::fs::read(path).map_err(|source| VerifyError::Io {
        path: path.into(),
        source,
    })?;
    let meta = record::read::metadata(&bytes).map_err(|source| VerifyError::Record {
        path: path.into(),
        source,
    })?;
    let (found, sha256) = rayon::join(
        || kind::check_file(path, &bytes, &meta, (n, seed, progress)),
        || provenance::sha256_hex(&bytes),
    );
    let (key, engine, unit, checked, total, traced, mut differences) = found?;
    let unlisted = cap_per_unit(&mut differences);
    Ok(Outcome {
        path: path.into(),
        sha256,
        key,
        engine,
        unit,
        checked,
        total,
        traced,
        differences,
        unlisted,
        sample: n,
        seed,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// `<file without .mcap>.verify.json`.
pub fn provenance_path(file: &Path) -> PathBuf {
    file.with_extension("verify.json")
}

/// The provenance document of a verify: a schema.org `CheckAction` whose object is the
/// file as it was read (its sha256) and whose result says what was recomputed and found.
pub fn document(o: &Outcome, start: SystemTime) -> Value {
    let args: Vec<String> = std::env::args().collect();
    let agree = o.differences.is_empty();
    let result = json!({
        "@type": "PropertyValue",
        "name": "verify",
        "value": if agree { "agrees" } else { "differs" },
        "unit": o.unit,
        "sample": o.sample,
        "seed": o.seed,
        "checked": o.checked,
        "total": o.total,
        "traced": o.traced,
        "differing": o.differing(),
        "differences": o.difference_lines(),
    });
    json!({
        "@context": "https://w3id.org/ro/crate/1.1/context",
        "@type": "CheckAction",
        "name": args.join(" "),
        "actionStatus": "http://schema.org/CompletedActionStatus",
        "startTime": utc(start),
        "endTime": utc(SystemTime::now()),
        "instrument": instrument(o.engine),
        "object": {
            "@id": o.path.display().to_string(),
            "@type": "File",
            "sha256": o.sha256,
        },
        "result": result,
        "environment": environment(),
        "additionalProperty": machine(o.engine, &o.key)
    })
}

/// Write the provenance of a verify beside the file it checked.
pub fn write_provenance(o: &Outcome, start: SystemTime) -> std::io::Result<PathBuf> {
    let path = provenance_path(&o.path);
    let mut bytes = serde_json::to_vec_pretty(&document(o, start)).expect("JSON serialises");
    bytes.push(b'\n');
    crate::run::write_atomic(&path, &bytes)?;
    Ok(path)
}

/// [`verify`], then its provenance beside the file: the outcome, and where the provenance
/// went (or why it could not be written, which does not fail the verify).
pub fn verify_and_record(
    path: &Path,
    n: usize,
    seed: u64,
    progress: bool,
) -> Result<(Outcome, std::io::Result<PathBuf>)> {
    let started = SystemTime::now();
    let o = verify(path, n, seed, progress)?;
    let written = write_provenance(&o, started);
    Ok((o, written))
}

/// Keep the first [`LISTED_PER_UNIT`] differences of each unit; the number dropped.
fn cap_per_unit(differences: &mut Vec<Difference>) -> usize {
    let before = differences.len();
    let mut seen: std::collections::HashMap<String, usize> = Default::default();
    differences.retain(|d| {
        let n = seen.entry(d.unit.clone()).or_default();
        *n += 1;
        *n <= LISTED_PER_UNIT
    });
    before - differences.len()
}

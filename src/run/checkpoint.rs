//! Checkpoints: the verdicts of one finished block of grid points, one small JSON file
//! each under `results/<key>.partial/`, written to a temporary name, synced and renamed,
//! so a file under its final name is always whole. Floats round-trip exactly
//! (serde_json's `float_roundtrip`), so a resumed run records the same bytes.

use crate::classify::{Class, Verdict};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Serialize, Deserialize)]
struct Stored {
    key: String,
    block: usize,
    first: usize,
    /// `[class code, amplitude, max_separation, k_star or -1, stick_fraction,
    /// stick_episodes, period]` per point.
    verdicts: Vec<(u8, f64, f64, i64, f64, u32, u32)>,
    /// The indicator values, point by point.
    indicators: Vec<crate::indicators::Values>,
}

pub fn path(dir: &Path, block: usize) -> PathBuf {
    dir.join(format!("block-{block:06}.json"))
}

/// Write the checkpoint of `block` atomically.
pub fn save(
    dir: &Path,
    key: &str,
    block: usize,
    first: usize,
    verdicts: &[Verdict],
) -> std::io::Result<()> {
    let stored = Stored {
        key: key.into(),
        block,
        first,
        verdicts: verdicts
            .iter()
            .map(|v| {
                (
                    v.class.code(),
                    v.amplitude,
                    v.max_separation,
                    v.k_star.map(|k| k as i64).unwrap_or(-1),
                    v.stick_fraction,
                    v.stick_episodes,
                    v.period,
                )
            })
            .collect(),
        indicators: verdicts.iter().map(|v| v.indicators).collect(),
    };
    let bytes = serde_json::to_vec(&stored).expect("checkpoint serialises");
    crate::run::write_atomic(&path(dir, block), &bytes)
}

/// Load the checkpoint of `block`, if there is one. `Err` explains why a file that exists
/// cannot be used.
pub fn load(
    dir: &Path,
    key: &str,
    block: usize,
    first: usize,
    len: usize,
) -> Option<Result<Vec<Verdict>, String>> {
    let p = path(dir, block);
    let bytes = match std::fs::read(&p) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => return Some(Err(e.to_string())),
    };
    Some(parse(&bytes, key, block, first, len))
}

fn parse(
    bytes: &[u8],
    key: &str,
    block: usize,
    first: usize,
    len: usize,
) -> Result<Vec<Verdict>, String> {
    let s: Stored = serde_json::from_slice(bytes).map_err(|e| format!("not a checkpoint: {e}"))?;
    if s.key != key
        || s.block != block
        || s.first != first
        || s.verdicts.len() != len
        || s.indicators.len() != len
    {
        return Err("written for another key or block".into());
    }
    s.verdicts
        .into_iter()
        .zip(s.indicators)
        .map(
            |(
                (c, amplitude, max_separation, k, stick_fraction, stick_episodes, period),
                indicators,
            )| {
                let class = Class::from_code(c).ok_or(format!("unknown class code {c}"))?;
                Ok(Verdict {
                    class,
                    amplitude,
                    max_separation,
                    k_star: (k >= 0).then_some(k as usize),
                    stick_fraction,
                    stick_episodes,
                    period,
                    indicators,
                })
            },
        )
        .collect()
}

//! A kind's parts as a run computes them: each checkpointed as
//! `<partial>/<part>.json` when it is done, so a killed run resumes with the parts it had;
//! floats round-trip exactly, so a resumed run writes the same bytes. A whole run
//! ([`super::figure`]) and a shard ([`super::figure_shard`]) both compute through here.

use super::{io, progress_bar, write_with, Options, Result, RunError};
use crate::experiment::{self, record, Part};
use crate::manifest::Figure;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a run of a kind did.
#[derive(Debug, Clone, PartialEq)]
pub enum FigureOutcome {
    /// A verified record was there; nothing was computed.
    Cached { path: PathBuf },
    Computed {
        path: PathBuf,
        /// Parts computed by this run, and taken from checkpoints.
        computed: usize,
        resumed: usize,
        seconds: f64,
    },
    /// Shard `K` of `N` was computed (or was there, verified) under `path`.
    Shard {
        path: PathBuf,
        computed: usize,
        resumed: usize,
        cached: bool,
    },
    /// A complete set of shards was merged into the record at `path`.
    Merged { path: PathBuf, shards: usize },
}

/// A part as a checkpoint and as a message of a shard file: its key and name beside it.
#[derive(Serialize, Deserialize)]
pub(super) struct Stored {
    pub key: String,
    pub part: String,
    pub data: Part,
}

fn checkpoint(dir: &Path, part: &str) -> PathBuf {
    dir.join(format!("{part}.json"))
}

fn load(dir: &Path, key: &str, part: &str) -> Option<std::result::Result<Part, String>> {
    let bytes = match std::fs::read(checkpoint(dir, part)) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => return Some(Err(e.to_string())),
    };
    Some(match serde_json::from_slice::<Stored>(&bytes) {
        Ok(s) if s.key == key && s.part == part => Ok(s.data),
        Ok(_) => Err("written for another key or part".into()),
        Err(e) => Err(format!("not a checkpoint: {e}")),
    })
}

/// Refuse a run of `share` of `fig`'s parts that is estimated too long (unless allowed);
/// otherwise the estimate in seconds, logged before anything is computed.
pub(super) fn check_cost(fig: &Figure, share: f64, opts: &Options) -> Result<f64> {
    let threads = rayon::current_num_threads();
    let steps = experiment::trajectory_steps(&fig.config) * share;
    let seconds = steps / (super::STEPS_PER_SECOND * threads as f64);
    if seconds > super::LONG_RUN_SECONDS && !opts.allow_long {
        return Err(RunError::TooLong {
            seconds,
            steps,
            threads,
        });
    }
    Ok(seconds)
}

/// The estimate counts every start and the exponent's whole budget to `settle.t_end`; a
/// start still unsettled runs on to `settle.t_max`, and the last batch of lines may pass the
/// budget, so a basin near its onset can take a few times as long.
pub(super) fn log_estimate(seconds: f64, parts: usize, of: usize, log: &dyn Fn(&str)) {
    let share = if parts == of {
        format!("{parts} parts")
    } else {
        format!("{parts} of the {of} parts")
    };
    log(&format!(
        "estimated: {seconds:.0} s for {share} on {} threads",
        rayon::current_num_threads()
    ));
}

/// The parts `owned` (indices into [`experiment::parts`]) of `fig`, in that order,
/// resuming from and saving checkpoints under `partial`; and how many came from
/// checkpoints.
pub(super) fn compute_parts(
    fig: &Figure,
    key: &str,
    owned: &[usize],
    partial: &Path,
    opts: &Options,
    log: &dyn Fn(&str),
) -> Result<(Vec<Part>, usize)> {
    if opts.force && partial.exists() {
        std::fs::remove_dir_all(partial).map_err(io(partial))?;
    }
    std::fs::create_dir_all(partial).map_err(io(partial))?;
    let names = experiment::parts(&fig.config);
    let mut parts: Vec<Option<Part>> = owned
        .iter()
        .map(|&k| match load(partial, key, &names[k]) {
            None => None,
            Some(Ok(p)) => Some(p),
            Some(Err(why)) => {
                log(&format!(
                    "checkpoint {} is not usable ({why}); recomputing it",
                    checkpoint(partial, &names[k]).display()
                ));
                None
            }
        })
        .collect();
    let resumed = parts.iter().filter(|p| p.is_some()).count();
    if resumed > 0 {
        log(&format!(
            "resumed {resumed} of {} parts from {}",
            owned.len(),
            partial.display()
        ));
    }
    let missing: Vec<usize> = (0..owned.len()).filter(|&i| parts[i].is_none()).collect();
    let total = missing.len() as u64 * experiment::work(&fig.config);
    let bar = progress_bar(
        opts.progress,
        total,
        &format!("{} {}", fig.config.kind(), fig.name),
    );
    let tick = |n: u64| bar.inc(n);
    let computed: Vec<(usize, Part)> = missing
        .par_iter()
        .map(|&i| {
            let name = &names[owned[i]];
            let part = experiment::compute(&fig.config, name, &tick);
            let stored = Stored {
                key: key.to_string(),
                part: name.clone(),
                data: part,
            };
            let path = checkpoint(partial, name);
            let bytes = serde_json::to_vec(&stored).expect("a part serialises");
            super::write_atomic(&path, &bytes).map_err(io(&path))?;
            Ok((i, stored.data))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    for (i, p) in computed {
        parts[i] = Some(p);
    }
    let parts = parts
        .into_iter()
        .map(|p| p.expect("every part done"))
        .collect();
    Ok((parts, resumed))
}

/// Write the record of `fig`'s `parts` (all of them, in order) to `path`.
pub(super) fn write_figure(fig: &Figure, key: &str, parts: &[Part], path: &Path) -> Result<()> {
    write_with(path, |w| record::write(w, key, &fig.config, parts))
}

//! Running a manifest of another kind than the map: the same cache, lock, checkpoints,
//! atomic write and provenance as a map, over the kind's parts (see [`crate::experiment`]).
//!
//! Each finished part is checkpointed as `results/<key>.partial/<part>.json`, so a killed
//! run resumes with the parts it had; floats round-trip exactly, so a resumed run writes
//! the same bytes.

use super::{
    io, lock, progress_bar, set_aside, tmp_name, write_with, Options, Paths, Result, RunError,
};
use crate::experiment::{self, record, Part};
use crate::manifest::kinds::FIGURE_ENGINE;
use crate::manifest::Figure;
use crate::record::RecordError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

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
}

#[derive(Serialize, Deserialize)]
struct Stored {
    key: String,
    part: String,
    data: Part,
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

/// Check that the file at `path` is a complete record of `fig` with `key`.
pub fn check_cached(
    path: &Path,
    fig: &Figure,
    key: &str,
) -> std::result::Result<record::FigureRecord, RecordError> {
    let rec = record::read(&std::fs::read(path)?)?;
    if rec.key != key {
        return Err(RecordError::Mismatch(format!("it records key {}", rec.key)));
    }
    if rec.config != fig.config {
        return Err(RecordError::Mismatch(
            "its recorded config differs from the manifest".into(),
        ));
    }
    Ok(rec)
}

pub fn run_figure(fig: &Figure, opts: &Options, log: &dyn Fn(&str)) -> Result<FigureOutcome> {
    let threads = rayon::current_num_threads();
    let steps = experiment::trajectory_steps(&fig.config);
    let seconds = steps / (super::STEPS_PER_SECOND * threads as f64);
    if seconds > super::LONG_RUN_SECONDS && !opts.allow_long {
        return Err(RunError::TooLong {
            seconds,
            steps,
            threads,
        });
    }
    let key = fig.key();
    let paths = Paths::new(&opts.results_dir, &key);
    std::fs::create_dir_all(&opts.results_dir).map_err(io(&opts.results_dir))?;
    let _lock = lock(&paths.lock)?;
    if paths.mcap.exists() && !opts.force {
        let check = check_cached(&paths.mcap, fig, &key);
        match super::reusable(&paths.mcap, check, opts, log) {
            Ok(()) => {
                log(&format!(
                    "used {} (verified); no integration",
                    paths.mcap.display()
                ));
                return Ok(FigureOutcome::Cached { path: paths.mcap });
            }
            Err(why) => set_aside(&paths.mcap, &why, log)?,
        }
    }
    let _ = std::fs::remove_file(tmp_name(&paths.mcap));
    let partial = &paths.partial;
    if opts.force && partial.exists() {
        std::fs::remove_dir_all(partial).map_err(io(partial))?;
    }
    std::fs::create_dir_all(partial).map_err(io(partial))?;
    let started = std::time::SystemTime::now();
    let start = Instant::now();
    let names = experiment::parts(&fig.config);
    let mut parts: Vec<Option<Part>> = names
        .iter()
        .map(|name| match load(partial, &key, name) {
            None => None,
            Some(Ok(p)) => Some(p),
            Some(Err(why)) => {
                log(&format!(
                    "checkpoint {} is not usable ({why}); recomputing it",
                    checkpoint(partial, name).display()
                ));
                None
            }
        })
        .collect();
    let resumed = parts.iter().filter(|p| p.is_some()).count();
    if resumed > 0 {
        log(&format!(
            "resumed {resumed} of {} parts from {}",
            names.len(),
            partial.display()
        ));
    }
    let missing: Vec<usize> = (0..names.len()).filter(|&k| parts[k].is_none()).collect();
    let total = missing.len() as u64 * experiment::work(&fig.config);
    let bar = progress_bar(
        opts.progress,
        total,
        &format!("{} {}", fig.config.kind(), fig.name),
    );
    let tick = |n: u64| bar.inc(n);
    let computed: Vec<(usize, Part)> = missing
        .par_iter()
        .map(|&k| {
            let part = experiment::compute(&fig.config, &names[k], &tick);
            let stored = Stored {
                key: key.clone(),
                part: names[k].clone(),
                data: part,
            };
            let path = checkpoint(partial, &names[k]);
            let bytes = serde_json::to_vec(&stored).expect("a part serialises");
            super::write_atomic(&path, &bytes).map_err(io(&path))?;
            Ok((k, stored.data))
        })
        .collect::<Result<_>>()?;
    bar.finish_and_clear();
    for (k, p) in computed {
        parts[k] = Some(p);
    }
    let parts: Vec<Part> = parts
        .into_iter()
        .map(|p| p.expect("every part done"))
        .collect();
    write_with(&paths.mcap, |w| record::write(w, &key, &fig.config, &parts))?;
    let _ = std::fs::remove_dir_all(partial);
    super::note_provenance(
        super::provenance::RunInfo {
            key: &key,
            start: started,
            inputs: vec![fig.path.clone()],
            outputs: vec![paths.mcap.clone()],
            shard: None,
            engine: FIGURE_ENGINE,
        },
        log,
    );
    Ok(FigureOutcome::Computed {
        path: paths.mcap,
        computed: missing.len(),
        resumed,
        seconds: start.elapsed().as_secs_f64(),
    })
}

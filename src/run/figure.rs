//! Running a manifest of another kind than the map: the same cache, lock, checkpoints,
//! atomic write, provenance and shards ([`super::figure_shard`]) as a map, over the kind's
//! parts (see [`crate::experiment`] and [`super::parts`]).

pub use super::parts::FigureOutcome;
use super::parts::{check_cost, compute_parts, log_estimate, write_figure};
use super::{io, lock, tmp_name, Options, Paths, Result, RunError};
use crate::experiment;
use crate::manifest::kinds::FIGURE_ENGINE;
use crate::manifest::Figure;
use std::time::Instant;

pub use crate::results::check_figure as check_cached;

pub fn run_figure(fig: &Figure, opts: &Options, log: &dyn Fn(&str)) -> Result<FigureOutcome> {
    let seconds = check_cost(fig, 1.0, opts)?;
    let key = fig.key();
    let paths = Paths::new(&opts.results_dir, &key);
    std::fs::create_dir_all(&opts.results_dir).map_err(io(&opts.results_dir))?;
    let _lock = lock(&paths.lock)?;
    let check = || check_cached(&paths.mcap, fig, &key);
    if super::reuse(&paths.mcap, check, opts, log, "no integration", false)? {
        return Ok(FigureOutcome::Cached { path: paths.mcap });
    }
    if !opts.force {
        if let Some(count) = super::shard::complete_set(&opts.results_dir, &key) {
            log(&format!(
                "found all {count} shards of {key}; merging them instead of computing"
            ));
            match super::figure_shard::merge_locked(fig, opts, log) {
                Err(RunError::Merge { problems, .. }) => log(&format!(
                    "the shards cannot be merged ({problems}); computing every part instead"
                )),
                Ok(path) => {
                    return Ok(FigureOutcome::Merged {
                        path,
                        shards: count,
                    });
                }
                Err(e) => return Err(e),
            }
        }
    }
    let _ = std::fs::remove_file(tmp_name(&paths.mcap));
    let names = experiment::parts(&fig.config);
    log_estimate(seconds, names.len(), names.len(), log);
    let started = std::time::SystemTime::now();
    let start = Instant::now();
    let all: Vec<usize> = (0..names.len()).collect();
    let (parts, resumed) = compute_parts(fig, &key, &all, &paths.partial, opts, log)?;
    write_figure(fig, &key, &parts, &paths.mcap)?;
    let _ = std::fs::remove_dir_all(&paths.partial);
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
        computed: names.len() - resumed,
        resumed,
        seconds: start.elapsed().as_secs_f64(),
    })
}

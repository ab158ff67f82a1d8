//! Running a study: its variants one after another, each an ordinary run with all cores
//! (cached, checkpointed and resumable by its own key), under one progress bar.

use super::{progress_bar, run, Options, Outcome, Result};
use crate::kinds::map::Map;
use crate::manifest::Study;

/// Run every variant of `study`; returns each label with what its run did.
pub fn run_study(
    study: &Study,
    opts: &Options,
    log: &dyn Fn(&str),
) -> Result<Vec<(String, Outcome)>> {
    let total: u64 = study
        .variants
        .iter()
        .map(|v| v.manifest.config.grid().len() as u64)
        .sum();
    let bar = progress_bar(opts.progress, total, "");
    let mut done = 0;
    let mut outcomes = Vec::with_capacity(study.variants.len());
    for (n, v) in study.variants.iter().enumerate() {
        bar.set_message(format!(
            "{} {}/{} ({})",
            study.name,
            n + 1,
            study.variants.len(),
            v.label
        ));
        let shared = Options {
            bar: Some(bar.clone()),
            ..opts.clone()
        };
        let line = |s: &str| bar.suspend(|| log(&format!("[{}] {s}", v.label)));
        let outcome = run(&Map::figure(&v.manifest), &shared, &line)?;
        done += v.manifest.config.grid().len() as u64;
        bar.set_position(done);
        outcomes.push((v.label.clone(), outcome));
    }
    bar.finish_and_clear();
    Ok(outcomes)
}

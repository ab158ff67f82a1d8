//! Verifying the record of a kind beside the map by part: each sampled part (the friction
//! curve, a sweep of an orbit diagram, a point of a portrait, a value of a basin) is
//! recomputed and compared, leaf by leaf, with its recorded form.

use super::{diff_values, sample, Difference};
use crate::experiment::record::{recorded_parts, FigureRecord};
use crate::experiment::{self, Part};
use crate::manifest::kinds::FigureConfig;
use rayon::prelude::*;
use serde_json::Value;

/// A part as JSON without its kind's enum tag, so that fields read `[3].x[12]`.
fn untagged(part: &Part) -> Value {
    match serde_json::to_value(part).expect("a part serialises") {
        Value::Object(m) if m.len() == 1 => m.into_iter().next().expect("one").1,
        v => v,
    }
}

/// Check `n` parts (drawn with `seed`) of `rec`: the parts checked, their number, and the
/// differences; with `progress`, a bar on a terminal.
pub fn check(
    rec: &FigureRecord,
    n: usize,
    seed: u64,
    progress: bool,
) -> (usize, usize, Vec<Difference>) {
    let held: Vec<(usize, Part)> = recorded_parts(rec).into_iter().enumerate().collect();
    check_parts(&rec.config, &held, n, seed, progress)
}

/// [`check`] for the parts a file holds, `(index, part)` (a shard holds some of them).
pub fn check_parts(
    config: &FigureConfig,
    held: &[(usize, Part)],
    n: usize,
    seed: u64,
    progress: bool,
) -> (usize, usize, Vec<Difference>) {
    let names = experiment::parts(config);
    let picks = sample(held.len(), n, seed);
    let work = picks.len() as u64 * experiment::work(config);
    let bar = crate::run::progress_bar(progress, work, "verifying");
    let tick = |k: u64| bar.inc(k);
    let recomputed: Vec<(usize, Part)> = picks
        .par_iter()
        .map(|&i| (i, experiment::compute(config, &names[held[i].0], &tick)))
        .collect();
    bar.finish_and_clear();
    let mut differences = Vec::new();
    for (i, part) in recomputed {
        let k = held[i].0;
        let mut found = Vec::new();
        let old = untagged(&held[i].1);
        diff_values("", &old, &untagged(&part), &mut found);
        differences.extend(
            found
                .into_iter()
                .map(|(field, recorded, recomputed)| Difference {
                    unit: format!("part {}", names[k]),
                    field: if field.is_empty() {
                        "(whole part)".into()
                    } else {
                        field
                    },
                    recorded,
                    recomputed,
                }),
        );
    }
    (picks.len(), held.len(), differences)
}

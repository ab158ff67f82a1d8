//! Verifying the record or shard file of any kind by part: each sampled part (a map's
//! point, the friction curve, a sweep of an orbit diagram, a point of a portrait, a value
//! of a basin) is recomputed and compared, leaf by leaf, with its recorded form, and a
//! record gets the kind's further checks ([`Kind::check_more`]: a map replays its sampled
//! traced points). Which kind the
//! file holds comes from its metadata, through the registry (`crate::kinds`); a kind no
//! registered module has is an error, like any other damage.

use super::{check_cost, check_key, diff_values, sample, Difference, Found, Result, VerifyError};
use crate::experiment::record::{read, recorded_parts};
use crate::experiment::{key, Kind};
use crate::run::figure_shard::{is_figure_shard, read_shard};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::Path;

/// Check `n` parts (drawn with `seed`) of the kind's record or shard file `bytes` at `path`,
/// whose metadata is `meta` (a map's record names no kind); with `progress`, a bar on a
/// terminal.
pub fn check_file(
    path: &Path,
    bytes: &[u8],
    meta: &BTreeMap<String, String>,
    (n, seed, progress): (usize, u64, bool),
) -> Result<Found> {
    struct Check<'a> {
        path: &'a Path,
        bytes: &'a [u8],
        shard: bool,
        n: usize,
        seed: u64,
        progress: bool,
    }
    impl crate::kinds::Visit for Check<'_> {
        type Out = Result<Found>;
        fn visit<K: Kind>(self) -> Result<Found> {
            let rerr = |source| VerifyError::Record {
                path: self.path.into(),
                source,
            };
            let (file_key, config, held, total, rec) = if self.shard {
                let s = read_shard::<K>(self.bytes).map_err(rerr)?;
                let total = K::slots(&s.config);
                (s.key, s.config, s.parts, total, None)
            } else {
                let rec = read::<K>(self.bytes).map_err(rerr)?;
                let held: Vec<_> = recorded_parts(&rec).into_iter().enumerate().collect();
                let total = held.len();
                (rec.key.clone(), rec.config.clone(), held, total, Some(rec))
            };
            check_key(self.path, &file_key, key::<K>(&config), K::ENGINE)?;
            let threads = rayon::current_num_threads() as f64;
            // Every part of a kind costs alike, in time and in what it holds.
            let share = held.len() as f64 / total.max(1) as f64;
            let size = K::size(&config);
            let est = crate::run::Estimate {
                seconds: K::trajectory_steps(&config) / (crate::run::STEPS_PER_SECOND * threads)
                    * share,
                memory_bytes: size.per_thread_bytes * threads
                    + size.held_bytes * self.n.min(held.len()) as f64 / total.max(1) as f64,
                ..Default::default()
            };
            let unit = K::UNIT.noun();
            check_cost(self.path, est, self.n, held.len(), unit)?;
            let picks = sample(held.len(), self.n, self.seed);
            let more = |ids: &[usize]| match &rec {
                Some(rec) => K::check_more(&rec.data, self.bytes, ids).map_err(rerr),
                None => Ok((0, Vec::new())),
            };
            let ids: Vec<usize> = picks.iter().map(|&i| held[i].0).collect();
            let (mut d, replayed) = rayon::join(
                || check_parts::<K>(&config, &held, &picks, self.progress),
                || more(&ids),
            );
            let (traced, more_d) = replayed?;
            d.extend(more_d);
            Ok((
                file_key,
                K::ENGINE,
                unit,
                picks.len(),
                held.len(),
                traced,
                d,
            ))
        }
    }
    let kind = meta
        .get("kind")
        .map_or(crate::manifest::kinds::DEFAULT_KIND, String::as_str);
    let check = Check {
        path,
        bytes,
        shard: is_figure_shard(meta),
        n,
        seed,
        progress,
    };
    crate::kinds::with_kind(kind, check).unwrap_or_else(|| {
        Err(VerifyError::Record {
            path: path.into(),
            source: crate::kinds::unknown_in_record(kind),
        })
    })
}

/// Recompute the parts `picks` (indices into `held`, the parts a file holds as `(index,
/// part)`: a record holds all of them, a shard some) in batches of [`Kind::batch`], and
/// compare each with its held form, leaf by leaf: the differences.
pub fn check_parts<K: Kind>(
    config: &K::Config,
    held: &[(usize, K::Part)],
    picks: &[usize],
    progress: bool,
) -> Vec<Difference> {
    let names = K::parts(config);
    let work = picks
        .iter()
        .map(|&i| K::work(config, &names[held[i].0]))
        .sum();
    let bar = crate::run::progress_bar(progress, work, "verifying");
    let tick = |k: u64| bar.inc(k);
    let ids: Vec<usize> = picks.iter().map(|&i| held[i].0).collect();
    let recomputed: Vec<K::Part> = ids
        .par_chunks(K::batch(config).max(1))
        .flat_map_iter(|batch| K::compute_batch(config, batch, &tick))
        .collect();
    bar.finish_and_clear();
    let unit = crate::run::noun(1, K::UNIT.noun());
    let mut differences = Vec::new();
    for (&i, part) in picks.iter().zip(recomputed) {
        let k = held[i].0;
        let mut found = Vec::new();
        let as_json = |p: &K::Part| serde_json::to_value(p).expect("a part serialises");
        diff_values("", &as_json(&held[i].1), &as_json(&part), &mut found);
        differences.extend(
            found
                .into_iter()
                .map(|(field, recorded, recomputed)| Difference {
                    unit: format!("{unit} {}", names[k]),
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
    differences
}

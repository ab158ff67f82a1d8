//! What the one run path asks of a manifest of every kind, the map included: its parts
//! (see [`crate::experiment`]) are the slots, computed in batches of [`Kind::batch`] and
//! each batch checkpointed under `<partial>/` when it is done (`<part>.json` for a batch of
//! one part, `block-<b>.json` for a map's blocks of points), so a killed run resumes with
//! the batches it had; floats round-trip exactly, so a resumed run writes the same bytes.
//! Its shard files are [`super::figure_shard`]'s.

use super::figure_shard::{check_shard, write_shard};
use super::resume::{complete, resume};
use super::shard::Shard;
use super::{io, progress_bar, write_with, Estimate, MapStats, Options, Result, RunError, Unit};
use crate::experiment::{record, Figure, Kind};
use crate::record::RecordError;
use std::path::{Path, PathBuf};

/// A checkpoint: the parts of one batch, with the key and their names, so that a file
/// from another key, another split or another grid is not taken.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(bound = "")]
struct Checkpoint<K: Kind> {
    key: String,
    parts: Vec<String>,
    data: Vec<K::Part>,
}

/// The file of batch `b`, whose first part is named `first`: `<part>.json` when a batch is
/// one part (a kind's parts have names that suit a file), `block-<b>.json` (six digits) otherwise.
fn checkpoint(dir: &Path, batch: usize, b: usize, first: &str) -> PathBuf {
    match batch {
        1 => dir.join(format!("{first}.json")),
        _ => dir.join(format!("block-{b:06}.json")),
    }
}

fn load<K: Kind>(
    config: &K::Config,
    path: &Path,
    key: &str,
    names: &[&String],
) -> Option<std::result::Result<Vec<K::Part>, String>> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return None,
        Err(e) => return Some(Err(e.to_string())),
    };
    Some(match serde_json::from_slice::<Checkpoint<K>>(&bytes) {
        Ok(c) if c.key != key || c.parts.iter().ne(names.iter().copied()) => {
            Err("written for another key or other parts".into())
        }
        Ok(c) if c.data.len() != names.len() => Err("a part is missing".into()),
        Ok(c) => match c.data.iter().try_for_each(|p| K::check_part(config, p)) {
            Ok(()) => Ok(c.data),
            Err(why) => Err(why),
        },
        Err(e) => Err(format!("not a checkpoint: {e}")),
    })
}

/// Refuse a run of `share` of `fig`'s parts that would need more memory than a run may, is
/// estimated too long (unless allowed) or would write a record too large (unless allowed;
/// a shard is held to its merge's record); otherwise its estimate (time, memory, record),
/// logged before anything is computed.
fn check_cost<K: Kind>(fig: &Figure<K>, share: f64, opts: &Options) -> Result<Estimate> {
    let threads = rayon::current_num_threads();
    let gib = |b: f64| b / (1u64 << 30) as f64;
    let size = K::size(&fig.config);
    let memory = size.per_thread_bytes * threads as f64 + size.held_bytes;
    if memory > super::MAX_MEMORY_BYTES {
        return Err(RunError::TooBig {
            gib: gib(memory),
            shrink: size.shrink.into(),
        });
    }
    let steps = K::trajectory_steps(&fig.config) * share;
    let seconds = steps / (super::STEPS_PER_SECOND * threads as f64);
    if seconds > super::LONG_RUN_SECONDS && !opts.allow_long {
        return Err(RunError::TooLong {
            seconds,
            steps,
            threads,
        });
    }
    if size.record_bytes > super::LARGE_RECORD_BYTES && !opts.allow_large {
        return Err(RunError::TooLarge {
            gib: gib(size.record_bytes),
            what: size.record_what,
            shrink: size.shrink.into(),
        });
    }
    Ok(Estimate {
        seconds,
        memory_bytes: memory,
        record_bytes: size.record_bytes,
    })
}

/// The line logged before a kind's run: its time, and its memory and record size when the
/// kind estimates them ([`Kind::size`]). A basin's time counts every start and the
/// exponent's whole budget to `settle.t_end`; a start still unsettled runs on to
/// `settle.t_max`, and the last batch of lines may pass the budget, so a basin near its
/// onset can take a few times as long.
fn estimate_line(est: &Estimate, parts: usize, of: usize, unit: Unit) -> String {
    let share = if parts == of {
        format!("{parts} {}", super::noun(parts, unit.noun()))
    } else {
        format!("{parts} of the {of} {}", unit.noun())
    };
    let sized = if est.record_bytes > 0.0 {
        format!(
            ", {:.2} GiB of memory, a record of about {:.0} MB",
            est.memory_bytes / (1u64 << 30) as f64,
            est.record_bytes / 1e6
        )
    } else {
        String::new()
    };
    format!(
        "estimated: {:.0} s for {share} on {} threads{sized}",
        est.seconds,
        rayon::current_num_threads()
    )
}

/// The parts `owned` (indices into [`Kind::parts`]) of `fig`, in that order, computed in
/// batches of [`Kind::batch`] consecutive owned parts, each resumed from or saved as one
/// checkpoint under `partial`; and how many came from checkpoints.
fn compute_parts<K: Kind>(
    fig: &Figure<K>,
    key: &str,
    owned: &[usize],
    partial: &Path,
    opts: &Options,
    log: &dyn Fn(&str),
) -> Result<(Vec<K::Part>, usize)> {
    let c = &fig.config;
    let names = K::parts(c);
    let batch = K::batch(c).max(1);
    let span = |b: usize| &owned[b * batch..((b + 1) * batch).min(owned.len())];
    let named = |b: usize| span(b).iter().map(|&i| &names[i]).collect::<Vec<_>>();
    let file = |b: usize| checkpoint(partial, batch, b, &names[span(b)[0]]);
    let batches = resume(
        owned.len().div_ceil(batch),
        |b| load::<K>(c, &file(b), key, &named(b)),
        file,
        log,
    );
    let resumed: usize = batches.iter().flatten().map(Vec::len).sum();
    let unit = K::UNIT.noun();
    if resumed > 0 {
        log(&format!(
            "resumed {resumed} of {} {unit} from {}",
            owned.len(),
            partial.display()
        ));
    }
    let work = |b: usize| -> u64 { span(b).iter().map(|&i| K::work(c, &names[i])).sum() };
    let bar = match &opts.bar {
        Some(shared) => {
            let done: u64 = (0..batches.len())
                .filter(|&b| batches[b].is_some())
                .map(work)
                .sum();
            shared.inc(done);
            shared.clone()
        }
        None => {
            let total = (0..batches.len())
                .filter(|&b| batches[b].is_none())
                .map(work)
                .sum();
            progress_bar(opts.progress, total, &format!("{} {}", K::NAME, fig.name))
        }
    };
    let tick = |n: u64| bar.inc(n);
    let batches = complete(
        batches,
        || (),
        |(), b| {
            let stored = Checkpoint::<K> {
                key: key.to_string(),
                parts: named(b).into_iter().cloned().collect(),
                data: K::compute_batch(c, span(b), &tick),
            };
            let path = file(b);
            let bytes = serde_json::to_vec(&stored).expect("a part serialises");
            super::write_atomic(&path, &bytes).map_err(io(&path))?;
            Ok(stored.data)
        },
    )?;
    if opts.bar.is_none() {
        bar.finish_and_clear();
    }
    Ok((batches.into_iter().flatten().collect(), resumed))
}

/// What the one run path ([`super::run`], [`super::shard::run_shard`],
/// [`super::shard::merge`]) asks of a manifest of any kind, answered once from its [`Kind`]:
/// so the cache, the lock, setting aside, checkpoints, shards and provenance are written
/// once. The work is a list of *slots*, the kind's parts (a map's grid points), each a pure
/// function of the config; a shard owns some of them, and a checkpoint holds finished ones.
impl<K: Kind> Figure<K> {
    /// The engine string recorded in the provenance.
    pub(super) fn engine(&self) -> &'static str {
        K::ENGINE
    }

    /// The manifest file, for the provenance and messages.
    pub(super) fn input(&self) -> &Path {
        &self.path
    }

    /// How many slots the whole work has.
    pub(crate) fn slots(&self) -> usize {
        K::slots(&self.config)
    }

    /// The slots shard `shard` owns, in order.
    pub(super) fn owned(&self, shard: Shard) -> Vec<usize> {
        K::owned(&self.config, (shard.k, shard.n))
    }

    /// Refuse `owned` of the slots when they are estimated too costly (unless allowed);
    /// otherwise the line that tells the estimate, logged before anything is computed.
    pub(super) fn check_cost(&self, owned: usize, opts: &Options) -> Result<String> {
        let of = self.slots();
        let est = check_cost(self, owned as f64 / of.max(1) as f64, opts)?;
        Ok(estimate_line(&est, owned, of, K::UNIT))
    }

    /// Why the whole record at `path` is not this manifest's under `key`, if it is not.
    pub(super) fn check_record(&self, path: &Path, key: &str) -> std::result::Result<(), String> {
        crate::results::check_figure(path, self, key)
            .map(|_| ())
            .map_err(|e| e.to_string())
    }

    /// The slots of the shard file at `path`, if it is whole and is shard `shard` of this
    /// manifest under `key`; otherwise why not.
    pub(super) fn check_shard(
        &self,
        path: &Path,
        key: &str,
        shard: Shard,
    ) -> std::result::Result<Vec<(usize, K::Part)>, String> {
        check_shard(path, self, key, shard).map(|s| s.parts)
    }

    /// The slots `owned`, in that order, resuming from and saving checkpoints under the
    /// folder `partial` (there, and emptied by `--force`); and how many came from checkpoints.
    pub(super) fn compute(
        &self,
        key: &str,
        owned: &[usize],
        partial: &Path,
        opts: &Options,
        log: &dyn Fn(&str),
    ) -> Result<(Vec<K::Part>, usize)> {
        compute_parts(self, key, owned, partial, opts, log)
    }

    /// Write the record of every slot (in order) to `path`, atomically.
    pub(super) fn write_record(&self, key: &str, items: &[K::Part], path: &Path) -> Result<()> {
        write_with(path, |w| record::write::<K, _>(w, key, &self.config, items))
    }

    /// [`Figure::write_record`] of slots that came from shard files: the record they make
    /// must read back to them before it is put where a run would reuse it.
    pub(super) fn write_merged(&self, key: &str, items: &[K::Part], path: &Path) -> Result<()> {
        let mut bytes = Vec::new();
        let written =
            record::write::<K, _>(std::io::Cursor::new(&mut bytes), key, &self.config, items)
                .map(|_| ())
                .and_then(|()| record::read::<K>(&bytes))
                .and_then(|rec| {
                    (record::recorded_parts(&rec) == items)
                        .then_some(())
                        .ok_or_else(|| {
                            RecordError::Incomplete("its parts do not read back as written".into())
                        })
                });
        if let Err(e) = written {
            return Err(RunError::Merge {
                key: key.to_string(),
                problems: format!("the shards' parts do not make a record: {e}"),
            });
        }
        write_with(path, |mut w| {
            std::io::Write::write_all(&mut w, &bytes).map_err(RecordError::from)?;
            Ok(w)
        })
    }

    /// Write shard `shard`'s slots `owned` to `path`, atomically.
    pub(super) fn write_shard(
        &self,
        key: &str,
        shard: Shard,
        owned: &[usize],
        items: &[K::Part],
        path: &Path,
    ) -> Result<()> {
        let held: Vec<(usize, &K::Part)> = owned.iter().copied().zip(items).collect();
        write_with(path, |w| {
            write_shard::<K, _>(w, &self.config, key, (shard.k, shard.n), &held)
        })
    }

    /// What a computed record tells beside its counts.
    pub(super) fn stats(&self, items: &[K::Part], compute_seconds: f64) -> Option<MapStats> {
        K::chaotic(items).map(|chaotic| MapStats {
            chaotic,
            compute_seconds,
        })
    }
}

//! Resuming from checkpoints, for every kind of work: a map checkpoints blocks of grid
//! points ([`super::checkpoint`]), another kind its parts ([`super::figure`]). Each run
//! first takes the units whose checkpoints are usable ([`resume`]), then computes the rest
//! in parallel, each unit saving its own checkpoint as it finishes ([`complete`]). Only the
//! unit, its checkpoint's format and the noun of the log lines differ between the two, so
//! what is reused, what is logged and in which order the units come back is written once.

use super::Result;
use rayon::prelude::*;
use std::path::PathBuf;

/// The checkpoint of each of `n` units that has a usable one (`load(u)`: `None` when there
/// is none, `Err(why)` when it cannot be used, which is logged with its file `file(u)`, and
/// the unit recomputed).
pub fn resume<T>(
    n: usize,
    load: impl Fn(usize) -> Option<std::result::Result<T, String>>,
    file: impl Fn(usize) -> PathBuf,
    log: &dyn Fn(&str),
) -> Vec<Option<T>> {
    (0..n)
        .map(|u| match load(u) {
            None => None,
            Some(Ok(t)) => Some(t),
            Some(Err(why)) => {
                log(&format!(
                    "checkpoint {} is not usable ({why}); recomputing it",
                    file(u).display()
                ));
                None
            }
        })
        .collect()
}

/// Every unit of `units`: those resumed as they are, the missing ones computed in
/// parallel by `compute(workspace, u)` (which saves the unit's checkpoint), each worker
/// with one workspace from `init`. In unit order, whatever the thread count.
pub fn complete<T: Send, W>(
    mut units: Vec<Option<T>>,
    init: impl Fn() -> W + Sync + Send,
    compute: impl Fn(&mut W, usize) -> Result<T> + Sync + Send,
) -> Result<Vec<T>> {
    let missing: Vec<usize> = (0..units.len()).filter(|&u| units[u].is_none()).collect();
    let computed: Vec<(usize, T)> = missing
        .par_iter()
        .map_init(&init, |ws, &u| compute(ws, u).map(|t| (u, t)))
        .collect::<Result<_>>()?;
    for (u, t) in computed {
        units[u] = Some(t);
    }
    Ok(units
        .into_iter()
        .map(|t| t.expect("every unit is resumed or computed"))
        .collect())
}

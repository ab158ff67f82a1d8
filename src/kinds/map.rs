//! The map's computations: the verdicts of a batch of grid points and the traces of the
//! recorded points, as pure functions of a map's config.
//!
//! The map is not a [`crate::experiment::Kind`] (docs/architecture.md says why), but what
//! it computes lives here beside the kinds' modules, in one place that a map's run
//! (`run::map`) and `verify` (`run::verify::map`) both call: the numbers a record holds and
//! the numbers a verify recomputes come from the same lines. Those lines decide a map's
//! record (which problem is solved, which indicators a verdict carries, which points are
//! traced and how), so this file is in the map's engine fingerprint (`ENGINE_FILES` in
//! `build/fingerprint.rs`) as well as the kinds': a change here re-keys every map. Threads
//! stay with the callers: each function computes one batch.

use crate::classify::{classify_batch, Class, Problem, Verdict, Workspace};
use crate::grid::Grid;
use crate::indicators::Prepared;
use crate::manifest::Config;
use crate::replay::{trace_batch, Trace};

/// A map's config, resolved once into what its batches are computed with.
pub struct Points<'a> {
    config: &'a Config,
    problem: Problem,
    grid: Grid,
    indicators: Option<Prepared>,
}

impl<'a> Points<'a> {
    pub fn new(config: &'a Config) -> Points<'a> {
        let problem = config.problem();
        let indicators = config.indicators.map(|spec| Prepared::new(&problem, spec));
        Points {
            config,
            grid: config.grid(),
            problem,
            indicators,
        }
    }

    /// What one thread integrates its batches in: the observed window of its lanes.
    pub fn workspace(&self) -> Workspace {
        Workspace::new(&self.problem.time)
    }

    /// The verdicts of the grid points `ids` (at most [`crate::classify::LANES`]), in
    /// order, with the indicators the manifest asks for.
    pub fn verdicts(&self, ids: &[usize], ws: &mut Workspace) -> Vec<Verdict> {
        let pts: Vec<_> = ids.iter().map(|&id| self.grid.point(id)).collect();
        let mut verdicts = classify_batch(&self.problem, &pts, ws);
        if let Some(ind) = &self.indicators {
            for (v, values) in verdicts.iter_mut().zip(ind.values(&self.problem, &pts)) {
                v.indicators = values;
            }
        }
        verdicts
    }

    /// The points a finished map traces (which depends on every verdict), in id order, each
    /// with the amplitude its reference found, from which its replay starts the neighbour.
    pub fn recorded(&self, verdicts: &[Verdict]) -> Vec<(usize, f64)> {
        let classes: Vec<Class> = verdicts.iter().map(|v| v.class).collect();
        crate::record::select::recorded_points(&self.grid, &self.config.record, &classes)
            .into_iter()
            .map(|id| (id, verdicts[id].amplitude))
            .collect()
    }

    /// The traces of the points `(id, amplitude of its reference)` (at most
    /// [`crate::replay::TRACE_POINTS`]), in order, sampled every `record.decimate` steps:
    /// the amplitude sets the neighbour's start, so a verify replays with the file's.
    pub fn traces(&self, points: &[(usize, f64)]) -> Vec<Trace> {
        let items: Vec<_> = points
            .iter()
            .map(|&(id, amplitude)| (self.grid.point(id), amplitude))
            .collect();
        trace_batch(&self.problem, &items, self.config.record.decimate)
    }
}

//! The map of Fig. 3 as a [`Kind`]: its parts are the grid points, each a verdict,
//! computed [`LANES`] at a time and checkpointed in blocks of [`block_size`]; its record
//! streams the point messages and the traces of the recorded points through the map's own
//! writer (`crate::record::write`), and a verify replays the sampled traced points
//! ([`traces`]) beside the generic recomputation of the sampled verdicts.
//!
//! [`Points`] is what the map computes: the verdicts of a batch of grid points and the traces
//! of the recorded points, as pure functions of a map's config. Those lines decide a map's
//! record (which problem is solved, which indicators a verdict carries, which points are
//! traced and how), so this folder is in the map's engine fingerprint (`ENGINE_FILES` in
//! `build/fingerprint.rs`): a change here re-keys every map.

mod traces;

use crate::classify::{classify_batch, Class, Problem, Verdict, Workspace, LANES};
use crate::experiment::{
    lanes_bytes, Channel, Difference, Figure, FigureRecord, Files, Heading, Kind, Size, Tick, Unit,
};
use crate::grid::Grid;
use crate::indicators::Prepared;
use crate::integrate::Method;
use crate::manifest::{kinds::DEFAULT_KIND, Config, Manifest};
use crate::record::{self, Recorded, RunData};
use crate::replay::{trace_batch, Trace, TRACE_POINTS};
use rayon::prelude::*;
use std::path::Path;

/// A map's config, resolved once into what its batches are computed with.
pub struct Points {
    config: Config,
    problem: Problem,
    grid: Grid,
    indicators: Option<Prepared>,
}

impl Points {
    pub fn new(config: &Config) -> Points {
        let problem = config.problem();
        let indicators = config.indicators.map(|spec| Prepared::new(&problem, spec));
        Points {
            config: config.clone(),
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

/// Grid points per checkpoint block: about 64 blocks per grid (so two or more cores stay
/// busy to the end), a whole number of SIMD batches, at most 1024 points. It depends on the
/// grid alone, so a resumed run finds the blocks of the interrupted one whatever its
/// thread count.
pub fn block_size(points: usize) -> usize {
    (points.div_ceil(64).div_ceil(LANES) * LANES).clamp(LANES, 1024)
}

/// Bytes a record takes per point message and per recorded sample (a trajectory message and
/// its `_x` copy), compressed: measured on Fig. 3's record (10000 points in 0.86 MB; 150
/// recorded points of 2001 samples in 31.4 MB more), rounded up.
const RECORD_BYTES_PER_POINT: f64 = 100.0;
const RECORD_BYTES_PER_SAMPLE: f64 = 110.0;

/// The most points a record of `config` traces (the sub-grid, the listed nodes and every
/// edge point asked for: how many edge points there are is known only after the run), and
/// the samples of each traced point's trajectories.
fn recorded_bound(config: &Config) -> (usize, usize) {
    let grid = config.grid();
    let r = &config.record;
    let [sv, sg] = r.stride;
    let sub_grid = if sv > 0 && sg > 0 {
        (grid.v_star.n / sv) * (grid.gamma.n / sg)
    } else {
        0
    };
    let points = (sub_grid + r.points.len() + r.edge_points).min(grid.len());
    (points, config.time_grid().n_steps / r.decimate.max(1) + 1)
}

/// The name of grid point `id` as a part: `(i, j) (id N)`, its node and its id.
fn name(grid: &Grid, id: usize) -> String {
    let (i, j) = grid.ij(id);
    format!("({i}, {j}) (id {id})")
}

/// The id in a part's [`name`].
fn id_of(part: &str) -> Option<usize> {
    part.rsplit_once("(id ")?.1.strip_suffix(')')?.parse().ok()
}

/// The map: a manifest without `kind` (or with `"kind": "map"`).
#[derive(Debug, Clone, PartialEq)]
pub struct Map;

impl Map {
    /// A map manifest as the map's [`Figure`] (a study's variants are parsed as manifests).
    pub fn figure(m: &Manifest) -> Figure<Map> {
        Figure {
            path: m.path.clone(),
            name: m.name.clone(),
            title: m.title.clone(),
            description: m.description.clone(),
            config: m.config.clone(),
            base: None,
        }
    }

    /// The map's manifest of a [`Figure`], as the map's report takes it.
    fn manifest(fig: &Figure<Map>) -> Manifest {
        Manifest {
            path: fig.path.clone(),
            name: fig.name.clone(),
            title: fig.title.clone(),
            description: fig.description.clone(),
            config: fig.config.clone(),
        }
    }
}

impl Kind for Map {
    const NAME: &'static str = DEFAULT_KIND;
    const ENGINE: &'static str = crate::manifest::ENGINE;
    const UNIT: Unit = Unit::Points;
    type Config = Config;
    type Part = Verdict;
    type Data = Recorded;

    fn parse(path: &Path, text: &str) -> crate::manifest::Result<(Heading, Config)> {
        let m = Manifest::parse(path, text.as_bytes())?;
        let heading = Heading {
            name: m.name,
            title: Some(m.title),
            description: m.description,
            base: None,
        };
        Ok((heading, m.config))
    }

    /// The map's key predates the kinds' form: its config without `kind`, under its engine.
    fn canonical(config: &Config) -> String {
        config.canonical()
    }

    fn parts(config: &Config) -> Vec<String> {
        let grid = config.grid();
        (0..grid.len()).map(|id| name(&grid, id)).collect()
    }

    fn slots(config: &Config) -> usize {
        config.grid().len()
    }

    /// At most two integrations per point.
    fn trajectory_steps(config: &Config) -> f64 {
        config.grid().len() as f64 * 2.0 * config.time_grid().n_steps as f64
    }

    fn size(config: &Config) -> Size {
        let points = config.grid().len() as f64;
        let (recorded, samples) = recorded_bound(config);
        Size {
            per_thread_bytes: lanes_bytes(&config.time_grid()),
            held_bytes: points * 64.0,
            record_bytes: points * RECORD_BYTES_PER_POINT
                + (recorded * samples) as f64 * RECORD_BYTES_PER_SAMPLE,
            record_what: format!(
                "up to {recorded} recorded points (record.stride, record.points, record.edge_points) x {samples} samples per point (integration.t_end / integration.step / record.decimate)"
            ),
            shrink: "shrink the grid or integration.t_end / integration.step, or record fewer points or decimate more",
        }
    }

    /// Shard `k` of `n` owns every `n`-th batch of [`LANES`] points, so that a shard's
    /// lanes are neighbouring points as a whole run's are.
    fn owned(config: &Config, (k, n): (usize, usize)) -> Vec<usize> {
        (0..config.grid().len())
            .filter(|id| (id / LANES) % n == k - 1)
            .collect()
    }

    fn batch(config: &Config) -> usize {
        block_size(config.grid().len())
    }

    fn compute(config: &Config, part: &str, tick: Tick) -> Verdict {
        let id = id_of(part).expect("a map's parts are named by `name`");
        Self::compute_batch(config, &[id], tick)[0]
    }

    /// Each thread keeps the [`Points`] and the workspace of the last config it computed:
    /// a run's blocks reuse them rather than tabulate the forcing and allocate the lanes'
    /// window again for each block (Fig. 3: 100000 steps of forcing, a 12.8 MB window).
    /// A block's batches of [`LANES`] are rayon tasks of their own, so that a core that has
    /// no block left takes batches of the last blocks instead of waiting (Fig. 3's two
    /// threads ended up to half a second apart with a block of 160 points as the unit).
    /// What a batch computes depends neither on the reuse nor on which thread runs it.
    fn compute_batch(config: &Config, ids: &[usize], tick: Tick) -> Vec<Verdict> {
        thread_local! {
            static LAST: std::cell::RefCell<Option<(Points, Workspace)>> =
                const { std::cell::RefCell::new(None) };
        }
        ids.par_chunks(LANES)
            .flat_map_iter(|chunk| {
                let out = LAST.with_borrow_mut(|last| {
                    if last.as_ref().is_none_or(|(p, _)| p.config != *config) {
                        let points = Points::new(config);
                        let ws = points.workspace();
                        *last = Some((points, ws));
                    }
                    let (points, ws) = last.as_mut().expect("set above");
                    points.verdicts(chunk, ws)
                });
                tick(chunk.len() as u64);
                out
            })
            .collect()
    }

    /// A verdict from a file (a shard, a checkpoint) must be one a run can give: its
    /// divergence on a sample of the observed window.
    fn check_part(config: &Config, v: &Verdict) -> Result<(), String> {
        let tg = config.time_grid();
        match v.k_star {
            Some(k) if !(tg.k_transient..=tg.n_steps).contains(&k) => Err(format!(
                "k_star {k} is outside the observed window [{}, {}]",
                tg.k_transient, tg.n_steps
            )),
            _ => Ok(()),
        }
    }

    fn channels(config: &Config) -> Vec<Channel> {
        record::jsonschema::channels_for(config)
    }

    /// Traces the recorded points of the finished grid (which points those are depends on
    /// every verdict), then streams the record.
    fn write<W: std::io::Write + std::io::Seek + Send>(
        w: W,
        key: &str,
        config: &Config,
        verdicts: &[Verdict],
    ) -> record::Result<W> {
        let points = Points::new(config);
        let traces: Vec<(usize, Trace)> = points
            .recorded(verdicts)
            .par_chunks(TRACE_POINTS)
            .flat_map_iter(|items| items.iter().map(|&(id, _)| id).zip(points.traces(items)))
            .collect();
        let data = RunData {
            config,
            key,
            verdicts,
            traces: &traces,
        };
        record::write(w, &data)
    }

    fn read(bytes: &[u8]) -> record::Result<FigureRecord<Map>> {
        let rec = record::read(bytes)?;
        Ok(FigureRecord {
            key: rec.key.clone(),
            engine: rec.engine.clone(),
            config: rec.config.clone(),
            counts: rec.counts.clone(),
            data: rec,
        })
    }

    fn recorded_parts(_: &Config, rec: &Recorded) -> Vec<Verdict> {
        rec.verdicts.clone()
    }

    fn check_more(
        rec: &Recorded,
        bytes: &[u8],
        picks: &[usize],
    ) -> record::Result<(usize, Vec<Difference>)> {
        traces::check(rec, bytes, picks)
    }

    fn chaotic(verdicts: &[Verdict]) -> Option<usize> {
        Some(
            verdicts
                .iter()
                .filter(|v| v.class == Class::Chaotic)
                .count(),
        )
    }

    fn report(fig: &Figure<Map>, rec: &Recorded, _key: &str, paper: Option<&Recorded>) -> Files {
        crate::report::render(&Map::manifest(fig), rec, paper)
    }

    /// A map under another method than `rk4` draws what changes against the `rk4` map of
    /// the same grid.
    fn companion(config: &Config, _base: Option<&Config>) -> Option<Config> {
        (config.method() != Method::Rk4).then(|| {
            let mut paper = config.clone();
            paper.integration.method = Method::Rk4;
            paper
        })
    }
}

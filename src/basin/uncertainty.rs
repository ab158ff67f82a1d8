//! Final-state sensitivity: the uncertainty exponent (Grebogi, McDonald, Ott and Yorke
//! 1983) from nested lattices along random lines (pure, over a labelling function).
//!
//! A start (x0, v0) is uncertain at epsilon when x0 - epsilon or x0 + epsilon ends on
//! another attractor than x0 (a pair with an unsettled member does not count). The
//! fraction f(eps) of uncertain starts scales as eps^a; a, the *uncertainty exponent*, is
//! the slope of ln f against ln eps, and d = 2 - a is the dimension of the basin boundary
//! in the plane of starts (a = 1: smooth; a < 1: fractal).
//!
//! # Why lines and not independent random starts
//!
//! With independent starts, f(eps) at small eps is seen only by the few starts that fall
//! within eps of the boundary, so an interval narrow enough to tell 1 from 0.9 needs
//! hundreds of thousands of trajectories per value. Here each start is a point of a
//! lattice on a horizontal line at a random v0 and a random phase, so it is uniform in
//! the box as before, and every point serves as a centre and as a neighbour of others at
//! several epsilons: f is estimated without bias for the same definition, and a smooth
//! crossing of the line gives the same slope at every scale.
//!
//! The lattice is nested. Level 0 has spacing `epsilon_max` across the box; each level
//! below divides a cell by [`RATIO`]. A cell is *marked* when its two ends have other
//! labels, both settled. A cell is refined (its finer lattice computed over it and its two neighbours)
//! with probability 1 when it or a neighbour is marked, and with probability [`QUIET`]
//! otherwise, so structure that hides between two equal ends is still found, and its
//! count is weighted by the inverse of the product of those probabilities down the
//! nesting (a Horvitz-Thompson estimator: unbiased whatever the boundary). A refined
//! level-j cell gives the uncertainty of its centres at `k` times the level-(j+1)
//! spacing, for k in [`STEPS`].
//!
//! Lines are drawn in seeded batches until every epsilon has at least `min_uncertain`
//! uncertain centres or `budget` trajectories are spent. The fit takes the epsilons with
//! at least `min_uncertain`; its 95% interval is the widest of the percentile bootstrap
//! intervals (lines resampled, since the points of one line are correlated) of the full
//! fit and of the fits without its largest and without its smallest epsilon, so it
//! covers both the sampling and the choice of fit range.
//!
//! # Several partitions over the same starts
//!
//! [`estimate_partitions`] labels each point in N partitions at once (the basin kind's
//! attractors and wells) and gives an estimate of each from the same lines: a cell is
//! marked when its ends differ in any partition, and the stopping rule waits for every
//! partition. The refinement probabilities stay known, so each partition's weighted count
//! is still unbiased; and two partitions that are relabellings of each other (one
//! attractor per well) get the same marks, counts and bootstrap draws, hence the same
//! estimate to the bit.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use std::collections::BTreeMap;

use super::UNSETTLED;

/// The final state of each point asked for, in order ([`super::UNSETTLED`] for one that
/// had not settled).
pub type Labeller<'a> = dyn FnMut(&[(f64, f64)]) -> Vec<u32> + 'a;
/// The same in N partitions at once: each point's label in each.
pub type Labels<'a, const N: usize> = dyn FnMut(&[(f64, f64)]) -> Vec<[u32; N]> + 'a;

/// Each level of the lattice divides a cell by this.
pub const RATIO: i64 = 10;
/// The multiples of a level's spacing at which its centres are read.
pub const STEPS: [i64; 3] = [5, 2, 1];
/// The probability that a quiet cell (neither it nor a neighbour marked) is refined.
pub const QUIET: f64 = 1.0 / 32.0;
/// Lines drawn between two checks of the stopping rule.
pub const LINES_PER_BATCH: usize = 2;
/// Bootstrap resamples of each interval.
pub const RESAMPLES: usize = 400;

/// What the estimator is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Design {
    /// The largest epsilon, and level 0's spacing.
    pub epsilon_max: f64,
    /// Decades below it, one lattice level each.
    pub decades: usize,
    pub min_uncertain: u64,
    /// Trajectories after which no further batch of lines is drawn.
    pub budget: u64,
    pub seed: u64,
}

impl Design {
    /// The epsilons, decreasing: `epsilon_max`, then `k 10^-(j+1) epsilon_max` for every
    /// level j and k in [`STEPS`].
    pub fn epsilons(&self) -> Vec<f64> {
        self.ladder()
            .iter()
            .map(|&(j, k)| self.spacing(j + 1) * k as f64)
            .collect()
    }

    /// (level, k) of every epsilon, in the order of [`Design::epsilons`].
    fn ladder(&self) -> Vec<(usize, i64)> {
        let mut out = vec![(0, RATIO)];
        for j in 0..self.decades {
            out.extend(STEPS.iter().map(|&k| (j, k)));
        }
        out
    }

    /// `10^level` by products, exact for any level a design has (`f64::powi` is documented
    /// as free to round differently by platform).
    fn spacing(&self, level: usize) -> f64 {
        self.epsilon_max / (0..level).fold(1.0, |p, _| p * 10.0)
    }

    /// Level j's spacing in units of the finest.
    fn units(&self, level: usize) -> i64 {
        RATIO.pow((self.decades - level) as u32)
    }
}

/// The estimate at one value.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    pub epsilons: Vec<f64>,
    pub lines: u64,
    /// Trajectories integrated for it.
    pub trajectories: u64,
    /// Of those, the ones that had not settled.
    pub unsettled: u64,
    /// Uncertain centres found at each epsilon (unweighted).
    pub uncertain: Vec<u64>,
    /// The estimated fraction f(eps).
    pub fraction: Vec<f64>,
    /// Whether the fit used the epsilon.
    pub used: Vec<bool>,
    /// `ln(f_i / f_i+1) / ln(eps_i / eps_i+1)` between neighbouring epsilons (`None` where
    /// either fraction is 0).
    pub local_slope: Vec<Option<f64>>,
    /// `None` with fewer than two epsilons used.
    pub exponent: Option<f64>,
    pub interval: Option<(f64, f64)>,
}

/// Per line: the weighted uncertain count at each epsilon and the centres at each level.
#[derive(Debug, Clone)]
struct Tally {
    weighted: Vec<f64>,
    /// The same, unweighted (what the stopping rule and `min_uncertain` look at).
    raw: Vec<u64>,
    centres: Vec<f64>,
}

fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

fn unit_of(bits: u64) -> f64 {
    (bits >> 11) as f64 / (1u64 << 53) as f64
}

/// The refinement draw of cell `cell` of `level` on line `line`: a pure function of its
/// place, so it does not depend on the order in which cells are visited.
fn draw(seed: u64, line: u64, level: usize, cell: i64) -> f64 {
    unit_of(mix(mix(mix(seed ^ 0x5bd1_e995) ^ line)
        ^ ((level as u64) << 56)
        ^ cell as u64))
}

/// One line: its v0, where lattice point 0 lies, the centres' range, and its labels.
struct Line<const N: usize> {
    id: u64,
    v0: f64,
    origin: f64,
    n_lo: i64,
    n_hi: i64,
    labels: BTreeMap<i64, [u32; N]>,
    /// The cells of the current level to look at, with their parent's probability.
    candidates: Vec<(i64, f64)>,
}

impl<const N: usize> Line<N> {
    fn new(d: &Design, id: u64, x: (f64, f64), v: (f64, f64)) -> Line<N> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(mix(d.seed) ^ mix(id));
        let phase = unit_of(rng.next_u64());
        let v0 = v.0 + (v.1 - v.0) * unit_of(rng.next_u64());
        let unit = d.spacing(d.decades);
        let origin = x.0 - phase * d.epsilon_max;
        let n_lo = ((x.0 - origin) / unit).ceil() as i64;
        let mut n_hi = ((x.1 - origin) / unit).floor() as i64;
        while origin + n_hi as f64 * unit >= x.1 {
            n_hi -= 1;
        }
        let s0 = d.units(0);
        let candidates = (n_lo.div_euclid(s0)..=n_hi.div_euclid(s0))
            .map(|c| (c, 1.0))
            .collect();
        Line {
            id,
            v0,
            origin,
            n_lo,
            n_hi,
            labels: BTreeMap::new(),
            candidates,
        }
    }

    fn label(&self, n: i64) -> [u32; N] {
        self.labels[&n]
    }
}

/// What a batch of lines cost: trajectories, and of those the unsettled ones in each
/// partition.
struct Spent<const N: usize> {
    trajectories: u64,
    unsettled: [u64; N],
}

/// Labels every point not yet known, in line order then point order, so that the
/// labelling function sees the same sequence whatever the threads.
fn fill<const N: usize>(
    lines: &mut [Line<N>],
    wanted: &[Vec<i64>],
    unit: f64,
    label: &mut Labels<N>,
    spent: &mut Spent<N>,
) {
    let mut points = Vec::new();
    let mut at = Vec::new();
    for (li, (line, want)) in lines.iter().zip(wanted).enumerate() {
        for &n in want {
            if !line.labels.contains_key(&n) && at.last() != Some(&(li, n)) {
                points.push((line.origin + n as f64 * unit, line.v0));
                at.push((li, n));
            }
        }
    }
    if points.is_empty() {
        return;
    }
    let got = label(&points);
    assert_eq!(got.len(), points.len());
    spent.trajectories += points.len() as u64;
    for l in &got {
        for (u, &l) in spent.unsettled.iter_mut().zip(l) {
            *u += u64::from(l == UNSETTLED);
        }
    }
    for ((li, n), l) in at.into_iter().zip(got) {
        lines[li].labels.insert(n, l);
    }
}

/// A batch of lines from level 0 down, giving each line's tally in each partition.
fn run_batch<const N: usize>(
    d: &Design,
    lines: &mut [Line<N>],
    label: &mut Labels<N>,
    spent: &mut Spent<N>,
) -> Vec<[Tally; N]> {
    let unit = d.spacing(d.decades);
    let ladder = d.ladder();
    let mut tallies: Vec<[Tally; N]> = lines
        .iter()
        .map(|line| {
            let tally = Tally {
                weighted: vec![0.0; ladder.len()],
                raw: vec![0; ladder.len()],
                centres: (0..d.decades)
                    .map(|j| {
                        let s = d.units(j + 1);
                        (line.n_hi.div_euclid(s) - (line.n_lo + s - 1).div_euclid(s) + 1) as f64
                    })
                    .collect(),
            };
            std::array::from_fn(|_| tally.clone())
        })
        .collect();
    // Level 0's lattice over every cell with centres in the box and its neighbours.
    let s0 = d.units(0);
    let wanted: Vec<Vec<i64>> = lines
        .iter()
        .map(|l| {
            let (c_lo, c_hi) = (l.candidates[0].0, l.candidates[l.candidates.len() - 1].0);
            ((c_lo - 1)..=(c_hi + 2)).map(|c| c * s0).collect()
        })
        .collect();
    fill(lines, &wanted, unit, label, spent);
    for j in 0..d.decades {
        let (sj, sk) = (d.units(j), d.units(j + 1));
        // Which cells of level j are refined, with their probability.
        let mut chosen: Vec<Vec<(i64, f64)>> = Vec::with_capacity(lines.len());
        for line in lines.iter() {
            // An end that had not settled marks nothing: its pairs never count, and a cell
            // between it and a settled end is still refined with probability QUIET. A cell
            // is marked when its ends differ in any partition.
            let marked = |c: i64| {
                let (a, b) = (line.label(c * sj), line.label((c + 1) * sj));
                a.iter()
                    .zip(&b)
                    .any(|(&a, &b)| a != b && a != UNSETTLED && b != UNSETTLED)
            };
            let mut mine = Vec::new();
            for &(c, parent) in &line.candidates {
                let p = if marked(c - 1) || marked(c) || marked(c + 1) {
                    1.0
                } else {
                    QUIET
                };
                if p == 1.0 || draw(d.seed, line.id, j, c) < QUIET {
                    mine.push((c, parent * p));
                }
            }
            chosen.push(mine);
        }
        let wanted: Vec<Vec<i64>> = chosen
            .iter()
            .map(|cells| {
                let mut w: Vec<i64> = cells
                    .iter()
                    .flat_map(|&(c, _)| (0..=3 * RATIO).map(move |i| (c - 1) * sj + i * sk))
                    .collect();
                w.sort_unstable();
                w.dedup();
                w
            })
            .collect();
        fill(lines, &wanted, unit, label, spent);
        for ((line, cells), tally) in lines.iter_mut().zip(&chosen).zip(&mut tallies) {
            for &(c, pi) in cells {
                for i in 0..RATIO {
                    let n = c * sj + i * sk;
                    if n < line.n_lo || n > line.n_hi {
                        continue;
                    }
                    for (p, tally) in tally.iter_mut().enumerate() {
                        let centre = line.label(n)[p];
                        if centre == UNSETTLED {
                            continue;
                        }
                        let differs = |m: i64| {
                            let o = line.label(m)[p];
                            o != UNSETTLED && o != centre
                        };
                        for (e, &(level, k)) in ladder.iter().enumerate() {
                            if level == j && (differs(n - k * sk) || differs(n + k * sk)) {
                                tally.weighted[e] += 1.0 / pi;
                                tally.raw[e] += 1;
                            }
                        }
                    }
                }
            }
            line.candidates = cells
                .iter()
                .flat_map(|&(c, pi)| (0..RATIO).map(move |i| (c * RATIO + i, pi)))
                .collect();
        }
    }
    tallies
}

fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (sxy, sxx) = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx) * (p.0 - mx))
    });
    sxy / sxx
}

/// f(eps) from the tallies of `lines` (indices into `tallies`, repeats allowed).
fn fractions(d: &Design, tallies: &[Tally], lines: &mut dyn Iterator<Item = usize>) -> Vec<f64> {
    let ladder = d.ladder();
    let mut w = vec![0.0; ladder.len()];
    let mut c = vec![0.0; d.decades];
    for i in lines {
        for (a, b) in w.iter_mut().zip(&tallies[i].weighted) {
            *a += b;
        }
        for (a, b) in c.iter_mut().zip(&tallies[i].centres) {
            *a += b;
        }
    }
    ladder
        .iter()
        .zip(w)
        .map(|(&(j, _), w)| if c[j] > 0.0 { w / c[j] } else { 0.0 })
        .collect()
}

/// The slope over the epsilons `set` (indices) with a positive fraction.
fn exponent_of(eps: &[f64], f: &[f64], set: &[usize]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = set
        .iter()
        .filter(|&&e| f[e] > 0.0)
        .map(|&e| (libm::log(eps[e]), libm::log(f[e])))
        .collect();
    (pts.len() >= 2).then(|| slope(&pts))
}

fn percentile_interval(
    d: &Design,
    tallies: &[Tally],
    eps: &[f64],
    set: &[usize],
    stream: u64,
) -> Option<(f64, f64)> {
    let n = tallies.len() as u64;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(mix(d.seed ^ 0x9e37_79b9) ^ stream);
    let mut slopes: Vec<f64> = (0..RESAMPLES)
        .filter_map(|_| {
            let picks: Vec<usize> = (0..n).map(|_| (rng.next_u64() % n) as usize).collect();
            let f = fractions(d, tallies, &mut picks.into_iter());
            exponent_of(eps, &f, set)
        })
        .collect();
    if slopes.is_empty() {
        return None;
    }
    slopes.sort_by(f64::total_cmp);
    let at =
        |q: f64| slopes[((q * (slopes.len() - 1) as f64).round() as usize).min(slopes.len() - 1)];
    Some((at(0.025), at(0.975)))
}

/// Estimate the exponent over the box `x` by `v`, with `label` giving the final state of
/// each point asked for ([`super::UNSETTLED`] for one that had not settled).
pub fn estimate(d: &Design, x: (f64, f64), v: (f64, f64), label: &mut Labeller) -> Estimate {
    let [e] = estimate_partitions::<1>(d, x, v, &mut |pts| {
        label(pts).into_iter().map(|l| [l]).collect()
    });
    e
}

/// Estimate the exponent of N partitions over the same lines (see the module's
/// "Several partitions"), with `label` giving each point's label in each.
pub fn estimate_partitions<const N: usize>(
    d: &Design,
    x: (f64, f64),
    v: (f64, f64),
    label: &mut Labels<N>,
) -> [Estimate; N] {
    let eps = d.epsilons();
    let mut spent = Spent {
        trajectories: 0,
        unsettled: [0; N],
    };
    let mut tallies: Vec<[Tally; N]> = Vec::new();
    let mut raw = [(); N].map(|_| vec![0u64; eps.len()]);
    let mut next_line = 0u64;
    while spent.trajectories < d.budget && raw.iter().flatten().any(|&r| r < d.min_uncertain) {
        let mut lines: Vec<Line<N>> = (0..LINES_PER_BATCH as u64)
            .map(|i| Line::new(d, next_line + i, x, v))
            .collect();
        next_line += LINES_PER_BATCH as u64;
        for t in run_batch(d, &mut lines, label, &mut spent) {
            for (raw, t) in raw.iter_mut().zip(&t) {
                for (a, b) in raw.iter_mut().zip(&t.raw) {
                    *a += b;
                }
            }
            tallies.push(t);
        }
    }
    std::array::from_fn(|p| {
        let mine: Vec<Tally> = tallies.iter().map(|t| t[p].clone()).collect();
        fit(
            d,
            &eps,
            &mine,
            &raw[p],
            spent.trajectories,
            spent.unsettled[p],
        )
    })
}

/// One partition's estimate from its tallies.
fn fit(
    d: &Design,
    eps: &[f64],
    tallies: &[Tally],
    raw: &[u64],
    trajectories: u64,
    unsettled: u64,
) -> Estimate {
    let fraction = fractions(d, tallies, &mut (0..tallies.len()));
    let set: Vec<usize> = (0..eps.len())
        .filter(|&e| raw[e] >= d.min_uncertain && fraction[e] > 0.0)
        .collect();
    let exponent = exponent_of(eps, &fraction, &set);
    let interval = exponent.and_then(|_| {
        let mut variants = vec![set.clone()];
        if set.len() >= 3 {
            variants.push(set[1..].to_vec());
            variants.push(set[..set.len() - 1].to_vec());
        }
        variants
            .iter()
            .enumerate()
            .filter_map(|(i, s)| percentile_interval(d, tallies, eps, s, i as u64))
            .reduce(|a, b| (a.0.min(b.0), a.1.max(b.1)))
    });
    let local_slope = (0..eps.len().saturating_sub(1))
        .map(|i| {
            (fraction[i] > 0.0 && fraction[i + 1] > 0.0)
                .then(|| libm::log(fraction[i] / fraction[i + 1]) / libm::log(eps[i] / eps[i + 1]))
        })
        .collect();
    Estimate {
        used: (0..eps.len()).map(|e| set.contains(&e)).collect(),
        epsilons: eps.to_vec(),
        lines: tallies.len() as u64,
        trajectories,
        unsettled,
        uncertain: raw.to_vec(),
        fraction,
        local_slope,
        exponent,
        interval,
    }
}

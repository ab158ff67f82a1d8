//! Final-state sensitivity: the uncertainty exponent (Grebogi, McDonald, Ott and Yorke
//! 1983), as pure functions of a final-state matrix.
//!
//! A start (x0, v0) is uncertain at epsilon when x0 + epsilon or x0 - epsilon ends on
//! another attractor than x0. The fraction f(eps) of uncertain starts scales as eps^a; a,
//! the *uncertainty exponent*, is the slope of a least-squares line through
//! (ln eps, ln f) over the epsilons with at least [`MIN_UNCERTAIN`] uncertain starts, and
//! d = 2 - a is the dimension of the basin boundary in the plane of starts (a = 1: a smooth
//! boundary; a < 1: a fractal one). The interval is a percentile bootstrap over the starts
//! (the starts resampled with replacement from a seeded stream), so it is reproducible.

use rand_chacha::rand_core::{RngCore, SeedableRng};

/// An epsilon enters the fit only with at least this many uncertain starts.
pub const MIN_UNCERTAIN: u64 = 20;
/// Bootstrap resamples of the interval.
pub const RESAMPLES: usize = 400;

fn unit(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
}

/// `n` starts drawn uniformly in `[x_min, x_max] x [v_min, v_max]` from a ChaCha8 stream
/// seeded with `seed`.
pub fn draw_starts(seed: u64, n: usize, x: (f64, f64), v: (f64, f64)) -> Vec<(f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let a = x.0 + (x.1 - x.0) * unit(&mut rng);
            let b = v.0 + (v.1 - v.0) * unit(&mut rng);
            (a, b)
        })
        .collect()
}

/// The starts whose final state is asked for, in order: each start, then for every
/// epsilon its two neighbours `x0 - eps` and `x0 + eps`.
pub fn probes(starts: &[(f64, f64)], epsilons: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(starts.len() * (1 + 2 * epsilons.len()));
    for &(x, v) in starts {
        out.push((x, v));
        for &e in epsilons {
            out.push((x - e, v));
            out.push((x + e, v));
        }
    }
    out
}

/// Per start and epsilon, whether the start is uncertain, from the final states of
/// [`probes`] (in that order).
pub fn uncertain(finals: &[u32], epsilons: usize) -> Vec<Vec<bool>> {
    finals
        .chunks(1 + 2 * epsilons)
        .map(|c| {
            (0..epsilons)
                .map(|e| c[1 + 2 * e] != c[0] || c[2 + 2 * e] != c[0])
                .collect()
        })
        .collect()
}

/// The fit of the uncertainty exponent.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// Uncertain starts per epsilon.
    pub counts: Vec<u64>,
    /// The epsilons (by index) the fit used: those with at least [`MIN_UNCERTAIN`].
    pub used: Vec<usize>,
    /// The exponent, `None` with fewer than two usable epsilons.
    pub exponent: Option<f64>,
    /// Its 95% bootstrap interval.
    pub interval: Option<(f64, f64)>,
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

fn exponent_of(counts: &[u64], total: u64, epsilons: &[f64], used: &[usize]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = used
        .iter()
        .filter(|&&e| counts[e] > 0)
        .map(|&e| (epsilons[e].ln(), (counts[e] as f64 / total as f64).ln()))
        .collect();
    (pts.len() >= 2).then(|| slope(&pts))
}

/// Fit the exponent to `uncertain[start][epsilon]`, with a bootstrap interval seeded by
/// `seed`.
pub fn fit(uncertain: &[Vec<bool>], epsilons: &[f64], seed: u64) -> Fit {
    let n = uncertain.len();
    let count = |rows: &mut dyn Iterator<Item = &Vec<bool>>| {
        let mut c = vec![0u64; epsilons.len()];
        for r in rows {
            for (e, &u) in r.iter().enumerate() {
                c[e] += u64::from(u);
            }
        }
        c
    };
    let counts = count(&mut uncertain.iter());
    let used: Vec<usize> = (0..epsilons.len())
        .filter(|&e| counts[e] >= MIN_UNCERTAIN)
        .collect();
    let exponent = exponent_of(&counts, n as u64, epsilons, &used);
    let interval = exponent.map(|_| {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut slopes: Vec<f64> = (0..RESAMPLES)
            .filter_map(|_| {
                let mut pick = (0..n).map(|_| &uncertain[(rng.next_u64() % n as u64) as usize]);
                let c = count(&mut pick);
                exponent_of(&c, n as u64, epsilons, &used)
            })
            .collect();
        slopes.sort_by(f64::total_cmp);
        let at = |q: f64| {
            slopes[((q * (slopes.len() - 1) as f64).round() as usize).min(slopes.len() - 1)]
        };
        (at(0.025), at(0.975))
    });
    Fit {
        counts,
        used,
        exponent,
        interval,
    }
}

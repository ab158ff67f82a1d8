//! What a trajectory settles on, read off its Poincaré section (x and v at
//! t = 2 pi m / omega): the period of the attractor (pure).
//!
//! The period is the smallest p in `1..=p_max` for which the section repeats after p
//! points, within `tolerance` times the amplitude A in both x and v, over the second half
//! of the section; 0 when none does (aperiodic, or a period longer than `p_max`). Only the
//! second half is looked at, so that a cycle still settling at the start of the window is
//! not called aperiodic; a p is accepted only when that half holds two full repeats of it.

use serde::{Deserialize, Serialize};

fn default_p_max() -> u32 {
    8
}
fn default_tolerance() -> f64 {
    1e-2
}

/// How the period is read (`period` in a manifest).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PeriodRule {
    /// The longest period looked for, in forcing periods.
    #[serde(default = "default_p_max")]
    pub p_max: u32,
    /// Two section points are the same when x and v each differ by at most this times A.
    #[serde(default = "default_tolerance")]
    pub tolerance: f64,
}

impl Default for PeriodRule {
    fn default() -> Self {
        PeriodRule {
            p_max: default_p_max(),
            tolerance: default_tolerance(),
        }
    }
}

/// The period of the section `(x[i], v[i])` of a trajectory with amplitude `scale` (0 when
/// aperiodic or longer than `rule.p_max`), read over the section's second half.
pub fn period(x: &[f64], v: &[f64], scale: f64, rule: &PeriodRule) -> u32 {
    let n = x.len().min(v.len());
    let half = n / 2;
    repeat_period(&x[half..n], &v[half..n], scale, rule)
}

/// The smallest p whose repeat holds over the whole of `(x, v)`, which must hold two full
/// repeats of it; 0 when none does. For a section that is already past its transient (the
/// basin kind's settled starts).
pub fn repeat_period(x: &[f64], v: &[f64], scale: f64, rule: &PeriodRule) -> u32 {
    let n = x.len().min(v.len());
    let (x, v) = (&x[..n], &v[..n]);
    let tol = rule.tolerance * scale;
    let repeats = |p: usize| {
        (0..n - p).all(|i| (x[i + p] - x[i]).abs() <= tol && (v[i + p] - v[i]).abs() <= tol)
    };
    (1..=rule.p_max as usize)
        .take_while(|&p| n >= 2 * p)
        .find(|&p| repeats(p))
        .map_or(0, |p| p as u32)
}

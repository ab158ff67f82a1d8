//! The onset map's reading of its values: in each column of v*, where the basin boundary
//! turns fractal in each partition, against the column's Melnikov threshold gamma_c.
//!
//! A value is *fractal* when two witnesses say so: the uncertainty exponent's 95% interval
//! lies wholly below 1, and a test of the drawn grid says fractal. The grid's test is the
//! boundary basin entropy's log 2 criterion (S_bb > ln 2, Daza et al.) or the ball test
//! ([`crate::basin::entropy::ball_test`]). Both are needed because the log 2 criterion is
//! sufficient only: in a box that holds two labels the entropy is at most ln 2, so a
//! partition of two basins (the wells: right and left) can never pass it, however fractal
//! its boundary. A value that fails a witness counts as not fractal, so the bracket errs
//! towards a later onset, never an earlier one. gamma_f is the first fractal value of a
//! column, given as the bracket [last value before it, it]: the grid of gamma values is all
//! the map knows, so the onset is stated no finer than that. Each witness's own first
//! value is kept beside it.
//!
//! This is a pure function of the values' results, so a record's `/stickslip/onset`
//! messages can be recomputed from its basin messages and checked when it is read.

use super::basin::{BasinPart, Partition, UncertaintyMsg};
use crate::manifest::basin::BasinConfig;
use serde::{Deserialize, Serialize};

/// An interval's end within this of 1 is 1 at the three digits reported (a fit through
/// points on an exact line can round to 0.9999999999999998).
pub const AT_ONE: f64 = 5e-4;

/// Whether the exponent's interval lies wholly below 1.
pub fn below_one(u: &UncertaintyMsg) -> bool {
    u.fitted && u.interval_high < 1.0 - AT_ONE
}

/// Whether the exponent's interval holds 1.
pub fn holds_one(u: &UncertaintyMsg) -> bool {
    u.fitted && u.interval_low <= 1.0 + AT_ONE && 1.0 - AT_ONE <= u.interval_high
}

/// Whether the exponent of value `b` in partition `p` says fractal.
fn exponent_says(b: &BasinPart, p: Partition) -> bool {
    b.fit(p).is_some_and(below_one)
}

/// Whether the log 2 criterion on the drawn grid says fractal.
fn sbb_says(b: &BasinPart, p: Partition) -> bool {
    b.attractors.drawn && b.mixing(p).s_bb > std::f64::consts::LN_2
}

/// Whether the ball test on the drawn grid says fractal.
fn ball_says(b: &BasinPart, p: Partition) -> bool {
    b.attractors.drawn && b.mixing(p).ball_test == "fractal"
}

/// Whether value `b` is fractal in partition `p`: the exponent and a test of the grid.
pub fn fractal(b: &BasinPart, p: Partition) -> bool {
    exponent_says(b, p) && (sbb_says(b, p) || ball_says(b, p))
}

/// What a column says of one partition's onset.
pub const BRACKET: &str = "bracket";
/// The column's first value is already fractal: the onset lies below the range.
pub const BELOW_RANGE: &str = "below range";
/// No value of the column is fractal.
pub const NONE_IN_RANGE: &str = "no onset in range";

/// One partition's onset in one column.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bracket {
    /// [`BRACKET`], [`BELOW_RANGE`] or [`NONE_IN_RANGE`].
    pub onset: String,
    /// The last value before the first fractal one, and the first fractal one (0 where
    /// there is none), and both as fractions of gamma_c.
    pub gamma_f_low: f64,
    pub gamma_f_high: f64,
    pub ratio_low: f64,
    pub ratio_high: f64,
    /// Each value's verdict, in the column's order of gamma.
    pub fractal: Vec<bool>,
    /// Values above the first fractal one that are not fractal (0 for a clean onset).
    pub smooth_above: u64,
    /// The first gamma at which each witness alone says fractal (0 where it never does):
    /// which of them holds the onset back.
    pub exponent_from: f64,
    pub sbb_from: f64,
    pub ball_from: f64,
}

/// One column of the onset map (`/stickslip/onset`, at the log time of its index).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OnsetMsg {
    /// The column's index `j` in `1..=columns`.
    pub column: u64,
    pub v_star: f64,
    pub gamma_c: f64,
    /// The column's values of gamma, increasing.
    pub gamma: Vec<f64>,
    /// The well partition's onset (the one Melnikov's criterion speaks to), and the
    /// attractor partition's.
    pub wells: Bracket,
    pub attractors: Bracket,
    /// Whether an aperiodic attractor was found in the column, the first gamma with one,
    /// and it as a fraction of gamma_c (0 without).
    pub aperiodic: bool,
    pub gamma_a: f64,
    pub ratio_a: f64,
}

fn bracket(column: &[&BasinPart], p: Partition, gamma_c: f64) -> Bracket {
    let fractal: Vec<bool> = column.iter().map(|b| fractal(b, p)).collect();
    let first = fractal.iter().position(|&f| f);
    let gamma = |i: usize| column[i].attractors.gamma;
    let first_gamma = |says: fn(&BasinPart, Partition) -> bool| {
        column
            .iter()
            .find(|b| says(b, p))
            .map_or(0.0, |b| b.attractors.gamma)
    };
    let (onset, low, high) = match first {
        None => (NONE_IN_RANGE, 0.0, 0.0),
        Some(0) => (BELOW_RANGE, 0.0, gamma(0)),
        Some(i) => (BRACKET, gamma(i - 1), gamma(i)),
    };
    Bracket {
        onset: onset.to_string(),
        gamma_f_low: low,
        gamma_f_high: high,
        ratio_low: low / gamma_c,
        ratio_high: high / gamma_c,
        smooth_above: first.map_or(0, |i| fractal[i..].iter().filter(|&&f| !f).count() as u64),
        fractal,
        exponent_from: first_gamma(exponent_says),
        sbb_from: first_gamma(sbb_says),
        ball_from: first_gamma(ball_says),
    }
}

/// The columns of an onset map from its values in record order; empty without `onset`.
pub fn columns(c: &BasinConfig, parts: &[BasinPart]) -> Vec<OnsetMsg> {
    let Some(o) = &c.onset else {
        return Vec::new();
    };
    let n = o.ratio.n;
    parts
        .chunks(n)
        .enumerate()
        .map(|(j, chunk)| {
            let column: Vec<&BasinPart> = chunk.iter().collect();
            let gamma_c = c.column_gamma_c(j).expect("an onset map's column");
            let a = column.iter().find(|b| b.attractors.period.contains(&0));
            let gamma_a = a.map_or(0.0, |b| b.attractors.gamma);
            OnsetMsg {
                column: j as u64 + 1,
                v_star: o.v_star[j],
                gamma_c,
                gamma: column.iter().map(|b| b.attractors.gamma).collect(),
                wells: bracket(&column, Partition::Wells, gamma_c),
                attractors: bracket(&column, Partition::Attractors, gamma_c),
                aperiodic: a.is_some(),
                gamma_a,
                ratio_a: gamma_a / gamma_c,
            }
        })
        .collect()
}

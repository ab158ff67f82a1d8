//! The `basin` manifest's raw fields, their range checks, and the config they resolve to.

use super::*;
use crate::manifest::dynamics::{
    check_sweep, dynamics, finite, invalid, missing, At, Dynamics, Parameter, RawDynamics, Sweep,
};
use crate::manifest::{ManifestError, Result};
use std::path::Path;

/// The raw `basin` fields besides the dynamics.
pub(in crate::manifest) struct RawBasin {
    pub at: Option<At>,
    pub sweep: Option<Sweep>,
    pub onset: Option<Onset>,
    pub starts: Starts,
    pub settle: Settle,
    pub uncertainty: Option<Uncertainty>,
    pub draw: Option<Vec<usize>>,
}

fn cells(path: &Path, field: &str, c: &Cells) -> Result<()> {
    finite(
        path,
        &format!("{field}.min"),
        c.min,
        "a finite number with |min| <= 1e6",
    )?;
    finite(
        path,
        &format!("{field}.max"),
        c.max,
        "a finite number with |max| <= 1e6",
    )?;
    if c.max <= c.min {
        return Err(invalid(
            path,
            &format!("{field}.max"),
            c.max,
            &format!(
                "min < max (min is {}): the box must not be empty or inverted",
                c.min
            ),
        ));
    }
    if !(1..=MAX_STARTS_PER_AXIS).contains(&c.n) {
        return Err(invalid(
            path,
            &format!("{field}.n"),
            c.n,
            "a whole number from 1 to 2000",
        ));
    }
    Ok(())
}

fn check_starts(path: &Path, starts: &Starts) -> Result<()> {
    if starts.len() > 4_000_000 {
        return Err(invalid(
            path,
            "starts",
            starts.len(),
            "at most 4000000 starts (x.n times v.n)",
        ));
    }
    Ok(())
}

/// `settle`: three windows in `t_end`, `t_max` after it, a tolerance in range.
fn check_settle(path: &Path, settle: &Settle, dynamics: &Dynamics) -> Result<()> {
    let it = &dynamics.integration;
    let period = 2.0 * std::f64::consts::PI / dynamics.model.omega;
    if !(settle.t_end.is_finite() && settle.t_end >= it.step && settle.t_end <= 1e9) {
        return Err(invalid(
            path,
            "settle.t_end",
            settle.t_end,
            &format!("integration.step ({}) <= t_end <= 1e9", it.step),
        ));
    }
    // Three windows must fit before t_end.
    let most = ((settle.t_end / period).floor() as usize / 3).clamp(2, 10_000);
    if !(2..=most).contains(&settle.periods) {
        return Err(invalid(
            path,
            "settle.periods",
            settle.periods,
            &format!("a whole number from 2 to {most} (three windows must fit in settle.t_end)"),
        ));
    }
    if let Some(t_max) = settle.t_max {
        if !(t_max.is_finite() && t_max >= settle.t_end && t_max <= 1e9) {
            return Err(invalid(
                path,
                "settle.t_max",
                t_max,
                &format!("settle.t_end ({}) <= t_max <= 1e9", settle.t_end),
            ));
        }
    }
    if !(settle.tolerance.is_finite() && settle.tolerance > 0.0 && settle.tolerance <= 0.5) {
        return Err(invalid(
            path,
            "settle.tolerance",
            settle.tolerance,
            "0 < tolerance <= 0.5 (a fraction of the amplitude or of a tenth of the box)",
        ));
    }
    Ok(())
}

/// `uncertainty`: the scaling range, at least three decades, a budget for min_uncertain.
fn check_uncertainty(path: &Path, starts: &Starts, u: &Uncertainty) -> Result<()> {
    let side = starts.x.max - starts.x.min;
    let top = MAX_EPSILON_FRACTION * side;
    if let Some(e) = u.epsilon_max {
        if !(e.is_finite() && e > 0.0 && e <= top) {
            return Err(invalid(
                path,
                "uncertainty.epsilon_max",
                e,
                &format!(
                    "0 < epsilon_max <= {top} (1% of the box's x side, {side}: the scaling range)"
                ),
            ));
        }
    }
    if !(3..=5).contains(&u.decades) {
        return Err(invalid(
            path,
            "uncertainty.decades",
            u.decades,
            "a whole number from 3 to 5 (the fit must span at least three decades)",
        ));
    }
    if !(1..=1_000_000).contains(&u.min_uncertain) {
        return Err(invalid(
            path,
            "uncertainty.min_uncertain",
            u.min_uncertain,
            "a whole number from 1 to 1000000",
        ));
    }
    if !(u.min_uncertain..=MAX_BUDGET).contains(&u.budget) {
        return Err(invalid(
            path,
            "uncertainty.budget",
            u.budget,
            &format!(
                "uncertainty.min_uncertain ({}) <= budget <= {MAX_BUDGET} trajectories",
                u.min_uncertain
            ),
        ));
    }
    Ok(())
}

/// `onset`: increasing columns where gamma_c has a stick phase on the homoclinic orbit, a
/// scan of at least three fractions; it replaces `at`, `sweep` and `draw`, and needs
/// `uncertainty` (the exponent is one of its two witnesses).
fn check_onset(path: &Path, o: &Onset, dynamics: &Dynamics, raw: &RawBasin) -> Result<()> {
    // A recorded config holds the resolved forms: an empty `at`, and every value drawn.
    let values = o.v_star.len().saturating_mul(o.ratio.n);
    for (field, given) in [
        (
            "at",
            raw.at
                .as_ref()
                .is_some_and(|a| a.v_star.is_some() || a.gamma.is_some()),
        ),
        ("sweep", raw.sweep.is_some()),
        (
            "draw",
            raw.draw
                .as_ref()
                .is_some_and(|d| !d.iter().copied().eq(1..=values)),
        ),
    ] {
        if given {
            return Err(ManifestError::Field {
                path: path.into(),
                field: field.into(),
                message: "not allowed with `onset`: its columns give every point, and every value's basin is drawn (S_bb needs the grid)".into(),
            });
        }
    }
    if raw.uncertainty.is_none() {
        return Err(missing(
            path,
            "uncertainty",
            "an onset map needs the uncertainty exponent, one of its two witnesses",
        ));
    }
    let cusp = crate::melnikov::cusp(&dynamics.model);
    if !(1..=MAX_COLUMNS).contains(&o.v_star.len()) {
        return Err(invalid(
            path,
            "onset.v_star",
            format!("{} columns", o.v_star.len()),
            &format!("1 to {MAX_COLUMNS} belt speeds"),
        ));
    }
    for (j, &v) in o.v_star.iter().enumerate() {
        let field = format!("onset.v_star[{j}]");
        let gc = crate::melnikov::gamma_c(&dynamics.model, v);
        if !(v.is_finite() && v > 0.0 && v < cusp && gc > 0.0) {
            return Err(invalid(
                path,
                &field,
                v,
                &format!("0 < v_star < {cusp} (the cusp a / sqrt(2b)): where gamma_c(v_star) is defined with a stick phase on the homoclinic orbit"),
            ));
        }
        if j > 0 && v <= o.v_star[j - 1] {
            return Err(invalid(
                path,
                &field,
                v,
                &format!(
                    "above the column before it ({}): columns increase",
                    o.v_star[j - 1]
                ),
            ));
        }
    }
    let r = &o.ratio;
    if !(r.min.is_finite() && r.min > 0.0 && r.min <= MAX_RATIO) {
        return Err(invalid(
            path,
            "onset.ratio.min",
            r.min,
            &format!("0 < min <= {MAX_RATIO} (a fraction of gamma_c)"),
        ));
    }
    if !(r.max.is_finite() && r.max > r.min && r.max <= MAX_RATIO) {
        return Err(invalid(
            path,
            "onset.ratio.max",
            r.max,
            &format!(
                "min ({}) < max <= {MAX_RATIO}: the range of gamma must not be empty",
                r.min
            ),
        ));
    }
    if !(3..=MAX_COLUMN_VALUES).contains(&r.n) {
        return Err(invalid(
            path,
            "onset.ratio.n",
            r.n,
            &format!("a whole number from 3 to {MAX_COLUMN_VALUES} (values per column)"),
        ));
    }
    if values > 1000 {
        return Err(invalid(
            path,
            "onset",
            values,
            "at most 1000 values (columns times onset.ratio.n)",
        ));
    }
    Ok(())
}

pub(in crate::manifest) fn basin(
    path: &Path,
    raw_dyn: RawDynamics,
    raw: RawBasin,
) -> Result<BasinConfig> {
    let (dynamics, _) = dynamics(path, raw_dyn)?;
    if let Some(o) = &raw.onset {
        check_onset(path, o, &dynamics, &raw)?;
        cells(path, "starts.x", &raw.starts.x)?;
        cells(path, "starts.v", &raw.starts.v)?;
        check_starts(path, &raw.starts)?;
        check_settle(path, &raw.settle, &dynamics)?;
        if let Some(u) = &raw.uncertainty {
            check_uncertainty(path, &raw.starts, u)?;
        }
        let values = o.v_star.len() * o.ratio.n;
        return Ok(BasinConfig {
            dynamics,
            at: At {
                v_star: None,
                gamma: None,
            },
            sweep: None,
            onset: raw.onset,
            starts: raw.starts,
            settle: raw.settle,
            uncertainty: raw.uncertainty,
            draw: (1..=values).collect(),
        });
    }
    let at = raw.at.unwrap_or(At {
        v_star: None,
        gamma: None,
    });
    if let Some(s) = &raw.sweep {
        check_sweep(path, s, &[Parameter::VStar, Parameter::Gamma], 1000)?;
    }
    let swept = raw.sweep.as_ref().map(|s| s.parameter.as_str());
    for (name, value) in [("v_star", at.v_star), ("gamma", at.gamma)] {
        let field = format!("at.{name}");
        match (value, swept == Some(name)) {
            (Some(_), true) => {
                return Err(invalid(
                    path,
                    &field,
                    value.unwrap_or_default(),
                    &format!("absent: the sweep gives {name}, so `at` may not fix it too"),
                ))
            }
            (None, false) => {
                return Err(missing(
                    path,
                    &field,
                    "a basin is taken at a fixed v_star and gamma (or a sweep of one of them)",
                ))
            }
            (Some(x), false) => finite(path, &field, x, "a finite number with |value| <= 1e6")?,
            (None, true) => {}
        }
    }
    cells(path, "starts.x", &raw.starts.x)?;
    cells(path, "starts.v", &raw.starts.v)?;
    check_starts(path, &raw.starts)?;
    check_settle(path, &raw.settle, &dynamics)?;
    if let Some(u) = &raw.uncertainty {
        check_uncertainty(path, &raw.starts, u)?;
    }
    let values = raw.sweep.as_ref().map_or(1, |s| s.n);
    let draw = match (raw.draw, values) {
        (Some(d), _) => d,
        (None, 1) => vec![1],
        // Spread evenly: the first, the middle and the last value.
        (None, n) => {
            let mut d = vec![1, n.div_ceil(2), n];
            d.dedup();
            d
        }
    };
    let mut sorted = draw.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if draw.is_empty() || draw.len() > 16 || sorted.len() != draw.len() {
        return Err(invalid(
            path,
            "draw",
            format!("{draw:?}"),
            "1 to 16 different sweep values (1-based indices)",
        ));
    }
    for (k, &d) in draw.iter().enumerate() {
        if !(1..=values).contains(&d) {
            return Err(invalid(
                path,
                &format!("draw[{k}]"),
                d,
                &format!("an index of the sweep, 1 to {values}"),
            ));
        }
    }
    if raw.uncertainty.is_none() && raw.sweep.is_some() && draw.len() < 2 {
        return Err(ManifestError::Field {
            path: path.into(),
            field: "uncertainty".into(),
            message:
                "missing; a sweep computes the uncertainty exponent or draws at least two basins"
                    .into(),
        });
    }
    Ok(BasinConfig {
        dynamics,
        at,
        sweep: raw.sweep,
        onset: None,
        starts: raw.starts,
        settle: raw.settle,
        uncertainty: raw.uncertainty,
        draw: sorted,
    })
}

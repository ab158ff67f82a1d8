//! What a basin record supports, computed first ([`Findings`]) and then written out: the
//! per-value table of `uncertainty.csv` and the text of `report.md`. A finding is stated
//! only as far as its interval or test supports it.

use super::coord;
use crate::experiment::basin::{BasinPart, Partition, UncertaintyMsg, WELL_LABELS};
use crate::experiment::onset::{below_one, holds_one};
use crate::experiment::{Figure, Kind};
use crate::manifest::basin::BasinConfig;
use crate::melnikov;
use std::fmt::Write;

pub(super) fn period_text(p: u64) -> String {
    if p == 0 {
        "aperiodic".into()
    } else {
        format!("period {p}")
    }
}

/// What the value is called in text: `gamma = 0.74` (or the fixed point without a sweep).
pub(super) fn value_text(c: &BasinConfig, b: &BasinPart) -> String {
    let a = &b.attractors;
    match &c.sweep {
        Some(s) => format!("{} = {}", s.parameter, coord(a.value)),
        None => format!("v* = {}, γ = {}", coord(a.v_star), coord(a.gamma)),
    }
}

/// The Melnikov gamma_c of a gamma sweep.
pub fn gamma_c(c: &BasinConfig) -> Option<f64> {
    let s = c.sweep.as_ref()?;
    (s.parameter == crate::manifest::kinds::Parameter::Gamma)
        .then(|| melnikov::gamma_c(&c.dynamics.model, c.at.v_star.unwrap_or(0.0)))
}

/// The first value at which an aperiodic attractor is found.
pub fn chaotic_onset(parts: &[BasinPart]) -> Option<f64> {
    parts
        .iter()
        .find(|b| b.attractors.period.contains(&0))
        .map(|b| b.attractors.value)
}

/// What the values of one record show along its sweep, in one partition.
#[derive(Debug, Clone, PartialEq)]
pub struct Findings {
    pub partition: Partition,
    /// The values whose exponent's interval lies wholly below 1, with its upper end, and
    /// the value from which on every interval does.
    pub exponent_below_one: Vec<(f64, f64)>,
    pub exponent_fractal_from: Option<f64>,
    /// How many values that tail holds.
    pub fractal_tail: usize,
    /// The values whose interval holds 1.
    pub exponent_smooth: Vec<f64>,
    /// The widest half-width of an interval below gamma_c (of any value without a gamma
    /// sweep), and its value.
    pub widest_below_threshold: Option<(f64, f64)>,
    /// The first drawn value with S_bb > ln 2, and the first the ball test calls fractal.
    pub sbb_fractal_at: Option<f64>,
    pub ball_fractal_at: Option<f64>,
    pub chaotic_at: Option<f64>,
    pub gamma_c: Option<f64>,
    /// Values with unsettled starts, and the most unsettled at one value.
    pub unsettled_values: usize,
    pub most_unsettled: u64,
    /// Trajectories for the drawn grids, and for the exponent at all values.
    pub grid_trajectories: u64,
    pub exponent_trajectories: u64,
}

impl Findings {
    pub fn of(c: &BasinConfig, parts: &[BasinPart], partition: Partition) -> Findings {
        let fits: Vec<&UncertaintyMsg> = parts.iter().filter_map(|b| b.fit(partition)).collect();
        let tail = fits.iter().rev().take_while(|u| below_one(u)).count();
        let gc = gamma_c(c);
        let drawn = || parts.iter().filter(|b| b.attractors.drawn);
        Findings {
            partition,
            exponent_below_one: fits
                .iter()
                .filter(|u| below_one(u))
                .map(|u| (u.value, u.interval_high))
                .collect(),
            exponent_fractal_from: (tail > 0).then(|| fits[fits.len() - tail].value),
            fractal_tail: tail,
            exponent_smooth: fits
                .iter()
                .filter(|u| holds_one(u))
                .map(|u| u.value)
                .collect(),
            widest_below_threshold: fits
                .iter()
                .filter(|u| u.fitted && gc.is_none_or(|g| u.gamma < g))
                .map(|u| (0.5 * (u.interval_high - u.interval_low), u.value))
                .max_by(|a, b| a.0.total_cmp(&b.0)),
            sbb_fractal_at: drawn()
                .find(|b| b.mixing(partition).s_bb > std::f64::consts::LN_2)
                .map(|b| b.attractors.value),
            ball_fractal_at: drawn()
                .find(|b| b.mixing(partition).ball_test == "fractal")
                .map(|b| b.attractors.value),
            chaotic_at: chaotic_onset(parts),
            gamma_c: gc,
            unsettled_values: parts.iter().filter(|b| b.attractors.unsettled > 0).count(),
            most_unsettled: parts
                .iter()
                .map(|b| b.attractors.unsettled)
                .max()
                .unwrap_or(0),
            grid_trajectories: (c.draw.len() * c.starts.len()) as u64,
            exponent_trajectories: fits.iter().map(|u| u.trajectories).sum(),
        }
    }
}

fn nums(xs: impl Iterator<Item = String>) -> String {
    xs.collect::<Vec<_>>().join(" ")
}

pub fn uncertainty_csv(parts: &[BasinPart]) -> Vec<u8> {
    let mut o = String::from(
        "partition,k,value,v_star,gamma,lines,trajectories,unsettled,uncertainty_exponent,interval_low,interval_high,boundary_dimension,s_b,s_bb,ball_s_bb,ball_sigma,ball_test,epsilons,epsilons_used,uncertain_per_epsilon,fraction_per_epsilon,local_slopes\n",
    );
    for (partition, b) in Partition::ALL
        .iter()
        .flat_map(|&p| parts.iter().map(move |b| (p, b)))
    {
        let Some(u) = b.fit(partition) else { continue };
        let a = &b.attractors;
        let m = b.mixing(partition);
        let num = |x: f64| {
            if u.fitted {
                x.to_string()
            } else {
                String::new()
            }
        };
        let drawn = |x: f64| {
            if a.drawn {
                x.to_string()
            } else {
                String::new()
            }
        };
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            u.partition,
            u.k,
            coord(u.value),
            coord(u.v_star),
            coord(u.gamma),
            u.lines,
            u.trajectories,
            u.unsettled,
            num(u.uncertainty_exponent),
            num(u.interval_low),
            num(u.interval_high),
            num(u.boundary_dimension),
            drawn(m.s_b),
            drawn(m.s_bb),
            drawn(m.ball_s_bb),
            drawn(m.ball_sigma),
            m.ball_test,
            nums(u.epsilons.iter().map(|e| e.to_string())),
            nums(
                u.epsilons
                    .iter()
                    .zip(&u.used)
                    .filter(|(_, &used)| used)
                    .map(|(e, _)| e.to_string())
            ),
            nums(u.uncertain.iter().map(|c| c.to_string())),
            nums(u.fraction.iter().map(|f| f.to_string())),
            nums(u.local_slope.iter().map(|f| format!("{f:.4}"))),
        );
    }
    o.into_bytes()
}

fn value_name(c: &BasinConfig) -> &str {
    c.sweep.as_ref().map_or("value", |s| s.parameter.as_str())
}

fn attractor_tables(o: &mut String, c: &BasinConfig, parts: &[BasinPart]) {
    for b in parts.iter().filter(|b| b.attractors.drawn) {
        let a = &b.attractors;
        let _ = writeln!(o, "## Basins at {}\n", value_text(c, b));
        let _ = writeln!(o, "| attractor | period | well | sticks | share of the starts | a section point (x, v) |\n|---|---|---|---|---|---|");
        for k in 0..a.id.len() {
            let first = a.point_attractor.iter().position(|&p| p == a.id[k]);
            let _ = writeln!(
                o,
                "| {} | {} | {} | {} | {:.2}% | {} |",
                a.id[k],
                period_text(a.period[k]),
                a.well[k],
                if a.sticks[k] { "yes" } else { "no" },
                100.0 * a.share[k],
                first.map_or(String::new(), |i| format!(
                    "({:.4}, {:.4})",
                    a.point_x[i], a.point_v[i]
                ))
            );
        }
        let unbounded = b.grid.iter().filter(|&&g| g == 0).count();
        let _ = writeln!(
            o,
            "\n{unbounded} of the {} starts left the bounds and {} had not settled by t = {}. Basin entropy over boxes of {} x {} starts: S_b = {:.3}, S_bb = {:.3} (above ln 2 = 0.693 is a sufficient sign of a fractal boundary); ball test ({} discs of radius {}): mean entropy {:.3} ± {:.3} against 0.440 for a smooth boundary, **{}**.\n",
            b.grid.len(),
            a.grid_unsettled,
            coord(c.settle.t_max()),
            a.entropy_box,
            a.entropy_box,
            a.s_b,
            a.s_bb,
            a.ball_balls,
            a.ball_radius,
            a.ball_s_bb,
            a.ball_sigma,
            a.ball_test
        );
        let n = b.wells.len().max(1) as f64;
        let shares: Vec<String> = WELL_LABELS
            .iter()
            .zip(&a.well_grid_starts)
            .map(|(&(_, name), &count)| format!("{:.2}% {name}", 100.0 * count as f64 / n))
            .collect();
        let _ = writeln!(
            o,
            "By well: {}. S_b = {:.3}, S_bb = {:.3}; ball test: mean entropy {:.3} ± {:.3}, **{}**.\n",
            shares.join(", "),
            a.well_s_b,
            a.well_s_bb,
            a.well_ball_s_bb,
            a.well_ball_sigma,
            a.well_ball_test
        );
    }
}

fn dash_or(fitted: bool, s: String) -> String {
    if fitted {
        s
    } else {
        "–".into()
    }
}

fn exponent_table(o: &mut String, c: &BasinConfig, parts: &[BasinPart], partition: Partition) {
    let sets = match partition {
        Partition::Attractors => "attractors",
        Partition::Wells => "wells reached",
    };
    let _ = writeln!(o, "| value | uncertainty exponent | 95% interval | epsilons in the fit | lines | trajectories | unsettled | {sets} | S_bb | ball test |\n|---|---|---|---|---|---|---|---|---|---|");
    for b in parts {
        let Some(u) = b.fit(partition) else { continue };
        let a = &b.attractors;
        let m = b.mixing(partition);
        let sets = match partition {
            Partition::Attractors => a.id.len(),
            Partition::Wells => a.well_grid_starts.iter().filter(|&&n| n > 0).count(),
        };
        let used: Vec<f64> = u
            .epsilons
            .iter()
            .zip(&u.used)
            .filter(|(_, &x)| x)
            .map(|(e, _)| *e)
            .collect();
        let range = match (used.first(), used.last()) {
            (Some(hi), Some(lo)) => format!(
                "{} of {} ({lo:.1e} to {hi:.1e})",
                used.len(),
                u.epsilons.len()
            ),
            _ => format!("0 of {}", u.epsilons.len()),
        };
        let _ = writeln!(
            o,
            "| {} | {} | {} | {range} | {} | {} | {} | {} | {} | {} |",
            value_text(c, b),
            dash_or(u.fitted, format!("{:.3}", u.uncertainty_exponent)),
            dash_or(
                u.fitted,
                format!("[{:.3}, {:.3}]", u.interval_low, u.interval_high)
            ),
            u.lines,
            u.trajectories,
            a.unsettled,
            if a.drawn || partition == Partition::Attractors {
                sets.to_string()
            } else {
                "–".into()
            },
            if a.drawn {
                format!("{:.3}", m.s_bb)
            } else {
                "–".into()
            },
            if a.drawn { m.ball_test } else { "–" },
        );
    }
}

/// `0.6, 0.7 (upper ends 0.999, 0.868)`.
fn list(values: &[(f64, f64)]) -> String {
    let v: Vec<String> = values.iter().map(|(v, _)| coord(*v)).collect();
    let h: Vec<String> = values.iter().map(|(_, h)| format!("{h:.3}")).collect();
    let word = if values.len() == 1 {
        "upper end"
    } else {
        "upper ends"
    };
    format!("{} ({word} {})", v.join(", "), h.join(", "))
}

/// The plain statement of what the sweep supports.
fn statement(c: &BasinConfig, f: &Findings) -> String {
    let name = value_name(c);
    let whose = match f.partition {
        Partition::Attractors => "the attractor partition",
        Partition::Wells => "the well partition",
    };
    let mut s = if f.exponent_below_one.is_empty() {
        format!("In {whose}, the exponent's interval lies wholly below 1 at no value of this sweep")
    } else {
        format!(
            "In {whose}, the exponent's interval lies wholly below 1 (a fractal boundary) at {name} = {}",
            list(&f.exponent_below_one)
        )
    };
    if let Some(v) = f.exponent_fractal_from.filter(|_| f.fractal_tail > 1) {
        let _ = write!(s, "; from {name} = {} on it does at every value", coord(v));
    }
    if !f.exponent_smooth.is_empty() {
        let _ = write!(
            s,
            "; it holds 1 (a boundary smooth at every scale this estimate sees) at {}",
            f.exponent_smooth
                .iter()
                .map(|v| coord(*v))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    match f.sbb_fractal_at {
        Some(v) => {
            let _ = write!(s, ". S_bb first passes ln 2 at {name} = {}", coord(v));
        }
        None => s.push_str(". S_bb passes ln 2 at none of the values drawn"),
    }
    match f.ball_fractal_at {
        Some(v) => {
            let _ = write!(
                s,
                ", and the ball test first calls the boundary fractal at {}",
                coord(v)
            );
        }
        None => s.push_str(", and the ball test calls none of them fractal"),
    }
    s.push('.');
    s
}

/// The threshold and the first aperiodic attractor, which both partitions are read against.
fn landmarks(f: &Findings) -> String {
    let mut s = String::new();
    if let Some(g) = f.gamma_c {
        let _ = write!(s, "The Melnikov threshold is γc = {g:.4}; ");
    }
    match f.chaotic_at {
        Some(v) => {
            let _ = write!(s, "an aperiodic attractor is first found at {}.", coord(v));
        }
        None => s.push_str("no aperiodic attractor is found."),
    }
    let mut cs = s.chars();
    cs.next()
        .map_or(String::new(), |c| c.to_uppercase().chain(cs).collect())
}

/// Where the well partition's boundary first reads fractal for good, against gamma_c.
fn onset_against_threshold(f: &Findings) -> Option<String> {
    let (g, at) = (f.gamma_c?, f.exponent_fractal_from?);
    let side = if at > g { "above" } else { "at or below" };
    Some(format!(
        "The well partition's interval lies below 1 at every value from γ = {} on, {side} γc = {g:.4}: this is the comparison Melnikov's criterion makes.",
        coord(at)
    ))
}

/// What each partition measures, in one sentence each.
const PARTITIONS: &str = "Every value is read in two partitions of the starts. The **attractor partition** (`basins.svg`) tells apart every attractor a start settles on, so its boundary turns fractal as soon as any two attractors' basins interleave, even two cycles in one well. The **well partition** (`wells.svg`) asks only where a start ends: in the right well, in the left, or crossing between them over its settled window; its boundary is the one the saddle's stable manifold draws, the one Melnikov's criterion predicts to break into a tangle at γc.";

pub fn markdown(
    fig: &Figure<impl Kind>,
    c: &BasinConfig,
    parts: &[BasinPart],
    key: &str,
) -> String {
    let f = Findings::of(c, parts, Partition::Attractors);
    let wf = Findings::of(c, parts, Partition::Wells);
    let mut o = super::heading::heading(fig, "basins.svg");
    let _ = writeln!(o, "{PARTITIONS}\n\n![wells](wells.svg)\n");
    let s = &c.starts;
    let _ = writeln!(
        o,
        "{} x {} starts at cell centres of x0 in [{}, {}], v0 in [{}, {}], integrated with {}. A start's attractor is read from windows of {} forcing periods of its Poincaré section: it has settled when the three windows ending at t = {} agree and a periodic one no longer drifts, or three consecutive later windows do by t = {}; otherwise it is unsettled and on no attractor. Two readings are one attractor when both are periodic with the same section points within {} of the larger of their amplitudes and a tenth of the box, or both aperiodic over overlapping ranges with amplitudes within a factor of 2 (docs/basins.md).\n",
        s.x.n,
        s.v.n,
        coord(s.x.min),
        coord(s.x.max),
        coord(s.v.min),
        coord(s.v.max),
        c.dynamics.integration.method,
        c.settle.periods,
        coord(c.settle.t_end),
        coord(c.settle.t_max()),
        c.settle.tolerance
    );
    attractor_tables(&mut o, c, parts);
    if let Some(d) = c.design() {
        let _ = writeln!(o, "## Final-state sensitivity\n");
        let _ = writeln!(
            o,
            "A start is uncertain at epsilon when x0 - epsilon or x0 + epsilon ends on another attractor (in the well partition: in another well, or crossing where it does not; pairs with an unsettled member do not count). Both partitions are read from the same starts, and a cell is refined when its ends differ in either. Starts are the points of nested lattices on random horizontal lines (seed {}), refined near the boundary and, with probability 1/32, elsewhere, each count weighted by the inverse of its refinement probability; epsilons from {:.1e} (1% of the box's x side unless set) down {} decades. Lines are drawn until every epsilon has {} uncertain starts in both partitions or {} trajectories are spent. The exponent is the slope of ln f against ln epsilon over the epsilons with at least {}; its 95% interval is the widest of the bootstrap intervals (lines resampled) of that fit and of the fits without its largest or its smallest epsilon. d = 2 - exponent is the dimension of the basin boundary.\n",
            d.seed,
            d.epsilon_max,
            d.decades,
            d.min_uncertain,
            d.budget,
            d.min_uncertain
        );
        for (p, heading) in [
            (Partition::Attractors, "Attractor partition"),
            (Partition::Wells, "Well partition"),
        ] {
            let _ = writeln!(o, "### {heading}\n");
            exponent_table(&mut o, c, parts, p);
            let _ = writeln!(o);
        }
        if c.sweep.is_some() {
            let _ = writeln!(o, "![uncertainty exponent](uncertainty.svg)\n");
            let _ = writeln!(o, "{}\n", statement(c, &f));
            let _ = writeln!(o, "{}\n", statement(c, &wf));
            if let Some(s) = onset_against_threshold(&wf) {
                let _ = writeln!(o, "{s}\n");
            }
            let _ = writeln!(o, "{}\n", landmarks(&f));
        }
    }
    for f in [&f, &wf] {
        if let Some((hw, v)) = f.widest_below_threshold {
            let _ = writeln!(
                o,
                "The widest interval of the {} partition{} has a half-width of {hw:.3}{}.\n",
                match f.partition {
                    Partition::Attractors => "attractor",
                    Partition::Wells => "well",
                },
                if f.gamma_c.is_some() {
                    " below γc"
                } else {
                    ""
                },
                if c.sweep.is_some() {
                    format!(" (at {})", coord(v))
                } else {
                    String::new()
                }
            );
        }
    }
    if f.unsettled_values > 0 {
        let _ = writeln!(
            o,
            "{} of the values have starts that had not settled (at most {} at one value).\n",
            f.unsettled_values, f.most_unsettled
        );
    }
    let steps = (c.settle.t_end / c.dynamics.integration.step).round() as u64;
    let _ = writeln!(
        o,
        "Cost: {} trajectories for the basins drawn and {} for the uncertainty exponent over all values, each of at least {steps} steps (to t = {}; unsettled starts go on to at most t = {}); `stickslip run` prints the seconds.\n",
        f.grid_trajectories,
        f.exponent_trajectories,
        coord(c.settle.t_end),
        coord(c.settle.t_max())
    );
    let _ = writeln!(
        o,
        "Per start: `basins.csv`; per attractor: `attractors.csv`{}. Record key `{key}`.",
        if c.uncertainty.is_some() {
            "; per value: `uncertainty.csv`"
        } else {
            ""
        }
    );
    o
}

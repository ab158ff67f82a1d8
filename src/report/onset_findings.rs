//! What an onset map supports, computed first ([`OnsetFindings`]) and then written out:
//! `onset.csv`, `onset_values.csv` and `report.md`. Each column's onset is a bracket on the
//! grid of gamma values; it is compared with gamma_c only as far as that bracket reaches.

use super::basin_findings::period_text;
use super::coord;
use crate::experiment::basin::{BasinPart, Partition};
use crate::experiment::onset::{self, Bracket, OnsetMsg};
use crate::experiment::{Figure, Kind};
use crate::manifest::basin::BasinConfig;
use std::fmt::Write;

/// A bracket's end this close to gamma_c is at gamma_c (the values are fractions of
/// gamma_c, multiplied out and divided back).
const AT_THRESHOLD: f64 = 1e-9;

/// Where a column's onset lies against its gamma_c.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Against {
    /// The bracket holds gamma_c: the onset is at the threshold, at the scan's resolution.
    Holds,
    /// The boundary is still smooth at or above gamma_c (the bracket lies above it), or
    /// never turns fractal in the scan, which reaches above gamma_c.
    Above,
    /// The boundary is fractal below gamma_c.
    Below,
}

impl Against {
    pub fn of(b: &Bracket) -> Against {
        match b.onset.as_str() {
            onset::NONE_IN_RANGE => Against::Above,
            _ if b.ratio_high < 1.0 - AT_THRESHOLD => Against::Below,
            _ if b.onset == onset::BRACKET && b.ratio_low >= 1.0 - AT_THRESHOLD => Against::Above,
            _ => Against::Holds,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Against::Holds => "holds γc",
            Against::Above => "above γc",
            Against::Below => "below γc",
        }
    }
}

/// The columns and how many of them fall each way, for each partition.
pub struct OnsetFindings {
    pub columns: Vec<OnsetMsg>,
    /// `(holds, above, below)` for the well partition, and for the attractor partition.
    pub wells: (usize, usize, usize),
    pub attractors: (usize, usize, usize),
    /// Columns in which a value above the first fractal one is not fractal.
    pub not_monotone: usize,
    /// The largest share of a value's starts that had not settled, and where.
    pub most_unsettled: (f64, f64, f64),
    /// Trajectories of the grids, and of the exponent over both partitions.
    pub grid_trajectories: u64,
    pub exponent_trajectories: u64,
}

fn tally(columns: &[OnsetMsg], pick: fn(&OnsetMsg) -> &Bracket) -> (usize, usize, usize) {
    let n = |a: Against| columns.iter().filter(|m| Against::of(pick(m)) == a).count();
    (n(Against::Holds), n(Against::Above), n(Against::Below))
}

impl OnsetFindings {
    pub fn of(c: &BasinConfig, parts: &[BasinPart]) -> OnsetFindings {
        let columns = onset::columns(c, parts);
        let share = |b: &BasinPart| {
            let a = &b.attractors;
            a.unsettled as f64 / a.starts.max(1) as f64
        };
        let most = parts
            .iter()
            .max_by(|a, b| share(a).total_cmp(&share(b)))
            .map_or((0.0, 0.0, 0.0), |b| {
                (share(b), b.attractors.v_star, b.attractors.gamma)
            });
        OnsetFindings {
            wells: tally(&columns, |m| &m.wells),
            attractors: tally(&columns, |m| &m.attractors),
            not_monotone: columns
                .iter()
                .filter(|m| m.wells.smooth_above > 0 || m.attractors.smooth_above > 0)
                .count(),
            columns,
            most_unsettled: most,
            grid_trajectories: parts
                .iter()
                .filter(|b| b.attractors.drawn)
                .map(|_| c.starts.len() as u64)
                .sum(),
            exponent_trajectories: parts
                .iter()
                .filter_map(|b| b.uncertainty.as_ref())
                .map(|u| u.trajectories)
                .sum(),
        }
    }
}

/// `1 column`, `3 columns`.
fn columns_text(n: usize) -> String {
    format!("{n} column{}", if n == 1 { "" } else { "s" })
}

fn partition_name(p: Partition) -> &'static str {
    match p {
        Partition::Attractors => "attractor",
        Partition::Wells => "well",
    }
}

/// `[0.624, 0.693]`, `≤ 0.416 (below the scan)`, or, when no value is fractal by both
/// witnesses, `none to 0.971`: not `> 0.971`, since a value without a fit or with a wide
/// interval is counted as not fractal without being shown smooth.
fn bracket_text(b: &Bracket, top: f64) -> String {
    match b.onset.as_str() {
        onset::BRACKET => format!("[{:.4}, {:.4}]", b.gamma_f_low, b.gamma_f_high),
        onset::BELOW_RANGE => format!("≤ {:.4} (below the scan)", b.gamma_f_high),
        _ => format!("none to {top:.4} (no onset in range)"),
    }
}

fn ratio_text(b: &Bracket) -> String {
    match b.onset.as_str() {
        onset::BRACKET => format!("[{:.2}, {:.2}]", b.ratio_low, b.ratio_high),
        onset::BELOW_RANGE => format!("≤ {:.2}", b.ratio_high),
        _ => "–".into(),
    }
}

fn or_dash(x: f64) -> String {
    if x > 0.0 {
        format!("{x:.4}")
    } else {
        "–".into()
    }
}

/// `onset.csv`: one row per column.
pub fn onset_csv(f: &OnsetFindings) -> Vec<u8> {
    let mut o = String::from("v_star,gamma_c");
    for p in ["well", "attractor"] {
        let _ = write!(
            o,
            ",{p}_onset,{p}_gamma_f_low,{p}_gamma_f_high,{p}_ratio_low,{p}_ratio_high,{p}_exponent_from,{p}_sbb_from,{p}_ball_from,{p}_smooth_above"
        );
    }
    o.push_str(",gamma_a,ratio_a\n");
    for m in &f.columns {
        let _ = write!(o, "{},{}", coord(m.v_star), m.gamma_c);
        for b in [&m.wells, &m.attractors] {
            let _ = write!(
                o,
                ",{},{},{},{},{},{},{},{},{}",
                b.onset,
                b.gamma_f_low,
                b.gamma_f_high,
                b.ratio_low,
                b.ratio_high,
                b.exponent_from,
                b.sbb_from,
                b.ball_from,
                b.smooth_above
            );
        }
        let _ = writeln!(o, ",{},{}", m.gamma_a, m.ratio_a);
    }
    o.into_bytes()
}

/// `onset_values.csv`: one row per value, both partitions' witnesses side by side.
pub fn values_csv(c: &BasinConfig, parts: &[BasinPart]) -> Vec<u8> {
    let mut o = String::from(
        "k,column,v_star,ratio,gamma,starts,unsettled,attractors,aperiodic,trajectories",
    );
    for p in ["well", "attractor"] {
        let _ = write!(
            o,
            ",{p}_exponent,{p}_interval_low,{p}_interval_high,{p}_s_bb,{p}_ball_test,{p}_fractal"
        );
    }
    o.push('\n');
    for b in parts {
        let a = &b.attractors;
        let (j, ratio) = c.column(a.k as usize).expect("an onset map's value");
        let trajectories = b.uncertainty.as_ref().map_or(0, |u| u.trajectories);
        let _ = write!(
            o,
            "{},{},{},{},{},{},{},{},{},{trajectories}",
            a.k,
            j + 1,
            coord(a.v_star),
            coord(ratio),
            a.gamma,
            a.starts,
            a.unsettled,
            a.id.len(),
            u8::from(a.period.contains(&0)),
        );
        for p in [Partition::Wells, Partition::Attractors] {
            let (e, lo, hi) = b.fit(p).filter(|u| u.fitted).map_or(
                (String::new(), String::new(), String::new()),
                |u| {
                    (
                        u.uncertainty_exponent.to_string(),
                        u.interval_low.to_string(),
                        u.interval_high.to_string(),
                    )
                },
            );
            let mixing = b.mixing(p);
            let _ = write!(
                o,
                ",{e},{lo},{hi},{},{},{}",
                mixing.s_bb,
                mixing.ball_test,
                u8::from(onset::fractal(b, p))
            );
        }
        o.push('\n');
    }
    o.into_bytes()
}

fn column_table(o: &mut String, c: &BasinConfig, f: &OnsetFindings) {
    let r = &c.onset.as_ref().expect("an onset map").ratio;
    let _ = writeln!(
        o,
        "| v* | γc | well partition: γf | γf/γc | against γc | exponent < 1 from | ball test from | attractor partition: γf | γf/γc | S_bb > ln 2 from | first aperiodic γa | γa/γc |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for m in &f.columns {
        let top = r.max * m.gamma_c;
        let _ = writeln!(
            o,
            "| {} | {:.4} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            coord(m.v_star),
            m.gamma_c,
            bracket_text(&m.wells, top),
            ratio_text(&m.wells),
            Against::of(&m.wells).as_str(),
            or_dash(m.wells.exponent_from),
            or_dash(m.wells.ball_from),
            bracket_text(&m.attractors, top),
            ratio_text(&m.attractors),
            or_dash(m.attractors.sbb_from),
            or_dash(m.gamma_a),
            if m.aperiodic {
                format!("{:.2}", m.ratio_a)
            } else {
                "–".into()
            },
        );
    }
    o.push('\n');
}

/// The intervals behind each column's bracket in one partition: the exponent and S_bb at
/// the last value before the onset and at the first fractal one.
fn evidence(o: &mut String, c: &BasinConfig, parts: &[BasinPart], f: &OnsetFindings, p: Partition) {
    let n = c.onset.as_ref().expect("an onset map").ratio.n;
    let _ = writeln!(
        o,
        "The evidence behind the {} partition's brackets (the exponent with its 95% interval, S_bb, the ball test):\n",
        partition_name(p)
    );
    for (m, column) in f.columns.iter().zip(parts.chunks(n)) {
        let b = match p {
            Partition::Wells => &m.wells,
            Partition::Attractors => &m.attractors,
        };
        let at = |g: f64| column.iter().find(|v| v.attractors.gamma == g);
        let say = |v: &BasinPart| {
            let fit = v
                .fit(p)
                .filter(|u| u.fitted)
                .map_or("no fit".to_string(), |u| {
                    format!(
                        "{:.3} [{:.3}, {:.3}]",
                        u.uncertainty_exponent, u.interval_low, u.interval_high
                    )
                });
            let mixing = v.mixing(p);
            format!(
                "γ = {:.4}: exponent {fit}, S_bb = {:.3}, ball test {}",
                v.attractors.gamma, mixing.s_bb, mixing.ball_test
            )
        };
        let text = match b.onset.as_str() {
            onset::BRACKET => format!(
                "smooth or undecided at {}; fractal at {}",
                at(b.gamma_f_low).map_or(String::new(), say),
                at(b.gamma_f_high).map_or(String::new(), say)
            ),
            onset::BELOW_RANGE => format!(
                "fractal already at the first value, {}",
                at(b.gamma_f_high).map_or(String::new(), say)
            ),
            _ => format!(
                "not fractal by both witnesses at any value; at the last, {}",
                column.last().map_or(String::new(), say)
            ),
        };
        let _ = writeln!(o, "- v* = {}: {text}.", coord(m.v_star));
    }
    o.push('\n');
}

/// The plain statement of where the measured onset agrees with Melnikov's curve.
fn statement(f: &OnsetFindings) -> String {
    let n = f.columns.len();
    let (h, a, b) = f.wells;
    let list = |want: Against| {
        f.columns
            .iter()
            .filter(|m| Against::of(&m.wells) == want)
            .map(|m| coord(m.v_star))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut s = format!(
        "**Against Melnikov's curve (well partition, {}):** the bracket of the onset holds γc in {}",
        columns_text(n),
        columns_text(h)
    );
    if h > 0 {
        let _ = write!(s, " (v* = {})", list(Against::Holds));
    }
    let _ = write!(
        s,
        "; the boundary is still smooth at γc, the onset lying above it, in {}",
        columns_text(a)
    );
    if a > 0 {
        let _ = write!(s, " (v* = {})", list(Against::Above));
    }
    let _ = write!(s, "; it is fractal below γc in {}", columns_text(b));
    if b > 0 {
        let _ = write!(s, " (v* = {})", list(Against::Below));
    }
    s.push_str(". Melnikov's criterion is necessary for a tangle, not sufficient for a fractal boundary a finite grid can see: an onset at or above γc is consistent with it, one below γc is not.");
    s
}

pub fn markdown(
    fig: &Figure<impl Kind>,
    c: &BasinConfig,
    parts: &[BasinPart],
    key: &str,
) -> String {
    let f = OnsetFindings::of(c, parts);
    let o_cfg = c.onset.as_ref().expect("an onset map");
    let mut o = format!("# {}\n\n", fig.title);
    if let Some(d) = &fig.description {
        let _ = writeln!(o, "{d}\n");
    }
    let u = c
        .uncertainty
        .as_ref()
        .expect("an onset map has an exponent");
    let _ = writeln!(
        o,
        "Record key `{key}`. {} columns of v*, each at {} values of γ from {} to {} times its own γc(v*); at every value {} x {} starts over x0 in [{}, {}], v0 in [{}, {}], settled over windows of {} forcing periods ending at t = {} (at most t = {}), {}, and the uncertainty exponent from at most {} trajectories (seed {}).\n",
        f.columns.len(),
        o_cfg.ratio.n,
        coord(o_cfg.ratio.min),
        coord(o_cfg.ratio.max),
        c.starts.x.n,
        c.starts.v.n,
        coord(c.starts.x.min),
        coord(c.starts.x.max),
        coord(c.starts.v.min),
        coord(c.starts.v.max),
        c.settle.periods,
        coord(c.settle.t_end),
        coord(c.settle.t_max()),
        c.dynamics.integration.method,
        u.budget,
        u.seed
    );
    let _ = writeln!(o, "A value's boundary is **fractal** when both witnesses say so: the uncertainty exponent's 95% interval lies wholly below 1, and a test of the drawn grid says fractal, either the log 2 criterion (the boundary basin entropy S_bb over boxes of {b} x {b} starts exceeds ln 2) or the ball test (discs of radius {r} cells). The log 2 criterion alone cannot serve: a box that holds two labels has an entropy of at most ln 2, so the well partition (right and left, rarely crossing) could never pass it. γf is the first fractal value of a column, given as the bracket [last value before it, it]; a value that fails a witness counts as not fractal, so a bracket errs towards a later onset. The well partition asks only which well a start ends in (the boundary Melnikov's criterion is about); the attractor partition tells every attractor apart. γa is the first γ of the column with an aperiodic attractor.\n", b = crate::experiment::basin::ENTROPY_BOX, r = crate::experiment::basin::BALL_RADIUS);
    let _ = writeln!(o, "![onset](onset.svg)\n");
    column_table(&mut o, c, &f);
    let _ = writeln!(o, "{}\n", statement(&f));
    let (h, a, b) = f.attractors;
    let _ = writeln!(
        o,
        "The attractor partition's bracket holds γc in {}, lies above it in {} and below it in {}: its boundary can interleave the basins of two cycles in one well without any tangle of the saddle's manifolds.\n",
        columns_text(h),
        columns_text(a),
        columns_text(b)
    );
    if f.not_monotone > 0 {
        let _ = writeln!(
            o,
            "In {} a value above the first fractal one is not fractal by both witnesses (`smooth_above` in onset.csv): there the onset is the first crossing, not a clean switch.\n",
            columns_text(f.not_monotone)
        );
    }
    evidence(&mut o, c, parts, &f, Partition::Wells);
    evidence(&mut o, c, parts, &f, Partition::Attractors);
    let (share, v, g) = f.most_unsettled;
    let _ = writeln!(
        o,
        "At most {:.1}% of a value's starts had not settled by t = {} (v* = {}, γ = {:.4}); they count in neither well and in no attractor.\n",
        100.0 * share,
        coord(c.settle.t_max()),
        coord(v),
        g
    );
    let _ = writeln!(
        o,
        "Cost: {} trajectories for the grids of starts and {} for the exponent (both partitions read the same trajectories).\n",
        f.grid_trajectories, f.exponent_trajectories
    );
    let _ = writeln!(o, "Attractors per value (`attractors.csv` has them all):\n");
    let n = o_cfg.ratio.n;
    for (m, column) in f.columns.iter().zip(parts.chunks(n)) {
        let kinds: Vec<String> = column
            .iter()
            .map(|b| {
                let a = &b.attractors;
                let mut periods = a.period.clone();
                periods.sort_unstable();
                let mut p: Vec<String> = Vec::new();
                for (i, &q) in periods.iter().enumerate() {
                    if i > 0 && periods[i - 1] == q {
                        continue;
                    }
                    let n = periods.iter().filter(|&&x| x == q).count();
                    let times = if n > 1 {
                        format!(" x{n}")
                    } else {
                        String::new()
                    };
                    p.push(format!("{}{times}", period_text(q)));
                }
                format!("{:.3}: {}", a.gamma, p.join(", "))
            })
            .collect();
        let _ = writeln!(o, "- v* = {}: {}", coord(m.v_star), kinds.join("; "));
    }
    let _ = writeln!(
        o,
        "\nFiles: `onset.svg`, `onset.csv` (one row per column), `onset_values.csv` (one row per value, both witnesses of both partitions), `uncertainty.csv` (every fit), `attractors.csv`, `wells.svg` (each column's basins by well at its first well-fractal value, or its last value)."
    );
    o
}

//! The indicators section of a map's report: what each indicator calls chaotic, how the
//! verdicts agree, where they disagree, what each costs in RK4 steps, and (under `rk4`)
//! how the two-trajectory exponent depends on `d0` at sticking points.

use crate::indicators::Indicators;
use crate::integrate::Method;
use crate::record::schema::{ChaosType, PointMsg};
use crate::record::Recorded;
use std::fmt::Write;

/// The figure of the three maps.
pub const SVG: &str = "indicators.svg";

/// The verdicts to compare: `(name, chaotic per point)`, the wandering verdict first.
pub fn verdicts(rec: &Recorded) -> Vec<(&'static str, Vec<bool>)> {
    let mut out = vec![("wandering", rec.points.iter().map(|p| p.chaotic).collect())];
    let Some(ind) = rec.config.indicators else {
        return out;
    };
    if let Some(l) = ind.lyapunov {
        out.push((
            "Lyapunov",
            rec.points
                .iter()
                .map(|p| p.lyapunov_chaotic == Some(true))
                .collect(),
        ));
        if rec.config.method() == Method::Rk4 {
            let thr = l.threshold;
            let by = |f: fn(&PointMsg) -> Option<f64>| {
                rec.points
                    .iter()
                    .map(|p| f(p).is_some_and(|x| x > thr))
                    .collect()
            };
            out.push(("two-trajectory (small d0)", by(|p| p.lyapunov_d0_small)));
            out.push(("two-trajectory (large d0)", by(|p| p.lyapunov_d0_large)));
        }
    }
    if ind.zero_one.is_some() {
        out.push((
            "0-1 test",
            rec.points
                .iter()
                .map(|p| p.k01_chaotic == Some(true))
                .collect(),
        ));
    }
    out
}

fn agreement(a: &[bool], b: &[bool]) -> (f64, f64) {
    let equal = a.iter().zip(b).filter(|(x, y)| x == y).count();
    let both = a.iter().zip(b).filter(|(x, y)| **x && **y).count();
    let either = a.iter().zip(b).filter(|(x, y)| **x || **y).count();
    (
        equal as f64 / a.len() as f64,
        if either == 0 {
            1.0
        } else {
            both as f64 / either as f64
        },
    )
}

/// The Markdown section, empty when the manifest asks for no indicator.
pub fn section(rec: &Recorded) -> String {
    let Some(ind) = rec.config.indicators else {
        return String::new();
    };
    let v = verdicts(rec);
    let mut o = String::new();
    let _ = writeln!(o, "\n## Indicators\n");
    definitions(&mut o, rec, &ind);
    agreement_tables(&mut o, rec, &v);
    below_threshold(&mut o, rec, &v);
    by_chaos_type(&mut o, rec, &v);
    cost(&mut o, rec, &ind);
    if rec.config.method() == Method::Rk4 && ind.lyapunov.is_some() {
        two_trajectory_artefact(&mut o, rec, &ind);
    }
    o
}

type Verdicts = [(&'static str, Vec<bool>)];

/// What each indicator computes and where it calls a point chaotic.
fn definitions(o: &mut String, rec: &Recorded, ind: &Indicators) {
    if let Some(l) = ind.lyapunov {
        let _ = writeln!(
            o,
            "- **Lyapunov exponent**: the largest, from the variational equations along the reference{}, renormalised every {} time units and averaged over the observed window. Chaotic above {} per unit time: a regular point's finite-time estimate over the window is off by about ln(10)/150 = 0.015 when its tangent vector changes tenfold between the ends.{}",
            if rec.config.method() == Method::Rk4 {
                " (sgn() has no derivative inside a step)"
            } else {
                ", with the saltation jump at every event (slip-slip crossing: dv scaled by a+/a-; slip to stick: dv = 0; stick to slip: none, the acceleration is continuous)"
            },
            l.every,
            l.threshold,
            if rec.config.method() == Method::Rk4 {
                format!(" Benettin's two-trajectory exponent is computed too, at d0 = {:e} and {:e}.", l.d0[0], l.d0[1])
            } else {
                String::new()
            }
        );
    }
    if let Some(z) = ind.zero_one {
        let _ = writeln!(
            o,
            "- **0-1 test** (Gottwald and Melbourne 2009, correlation method, modified mean square displacement, n_cut = N/10): x once per forcing period over its own observation of N = {} periods after the transient (the observed window has only about 48 periods), K the median of K_c over {} values of c in (pi/5, 4 pi/5) drawn with seed {}. Chaotic for K > {}.",
            z.periods, z.c_values, z.seed, z.threshold
        );
    }
}

/// Each indicator's count of chaotic points, and how often every two agree.
fn agreement_tables(o: &mut String, rec: &Recorded, v: &Verdicts) {
    let n = rec.points.len();
    let _ = writeln!(o, "\n![indicators]({SVG})\n");
    let _ = writeln!(o, "| indicator | chaotic points | share |\n|---|---|---|");
    for (name, c) in v {
        let k = c.iter().filter(|&&x| x).count();
        let _ = writeln!(o, "| {name} | {k} | {:.1}% |", 100.0 * k as f64 / n as f64);
    }
    let _ = writeln!(
        o,
        "\nAgreement matrix: the share of equal verdicts, and in brackets the Jaccard index of the chaotic sets.\n"
    );
    let _ = write!(o, "| |");
    for (name, _) in v {
        let _ = write!(o, " {name} |");
    }
    let _ = write!(o, "\n|---|");
    for _ in v {
        let _ = write!(o, "---|");
    }
    let _ = writeln!(o);
    for (a, ca) in v {
        let _ = write!(o, "| {a} |");
        for (_, cb) in v {
            let (eq, j) = agreement(ca, cb);
            let _ = write!(o, " {:.2}% ({j:.3}) |", 100.0 * eq);
        }
        let _ = writeln!(o);
    }
}

/// The wandering-chaotic points on or below the threshold, by the other indicators.
fn below_threshold(o: &mut String, rec: &Recorded, v: &Verdicts) {
    let n = rec.points.len();
    let below: Vec<usize> = (0..n)
        .filter(|&i| rec.points[i].chaotic && !rec.points[i].above_melnikov)
        .collect();
    let _ = writeln!(
        o,
        "\nThe {} wandering-chaotic points on or below the Melnikov threshold: {}.",
        below.len(),
        v[1..]
            .iter()
            .map(|(name, c)| format!(
                "{} of them chaotic by {name}",
                below.iter().filter(|&&i| c[i]).count()
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

/// The wandering-chaotic points by chaos type, and the other indicators' verdicts on them.
fn by_chaos_type(o: &mut String, rec: &Recorded, v: &Verdicts) {
    let n = rec.points.len();
    let _ = writeln!(
        o,
        "\nThe wandering-chaotic points by chaos type{}, and how many of them each other indicator calls chaotic:\n",
        if rec.config.method() == Method::Rk4 {
            " (under `rk4` the type is the stick proxy)"
        } else {
            ""
        }
    );
    let _ = write!(o, "| chaos type | wandering-chaotic |");
    for (name, _) in &v[1..] {
        let _ = write!(o, " chaotic by {name} |");
    }
    let _ = write!(o, " by all |\n|---|---|");
    for _ in v {
        let _ = write!(o, "---|");
    }
    let _ = writeln!(o);
    for kind in [ChaosType::StickSlip, ChaosType::SlipSlip] {
        let ids: Vec<usize> = (0..n)
            .filter(|&i| rec.points[i].chaotic && rec.points[i].chaos_type == kind)
            .collect();
        let share = |k: usize| {
            if ids.is_empty() {
                "–".to_string()
            } else {
                format!("{k} ({:.0}%)", 100.0 * k as f64 / ids.len() as f64)
            }
        };
        let _ = write!(o, "| {} | {} |", kind.as_str(), ids.len());
        for (_, c) in &v[1..] {
            let _ = write!(o, " {} |", share(ids.iter().filter(|&&i| c[i]).count()));
        }
        let all = ids
            .iter()
            .filter(|&&i| v[1..].iter().all(|(_, c)| c[i]))
            .count();
        let _ = writeln!(o, " {} |", share(all));
    }
}

/// Each indicator's cost in RK4 steps, from the recorded verdicts (deterministic).
fn cost(o: &mut String, rec: &Recorded, ind: &Indicators) {
    let n = rec.points.len();
    let tg = rec.config.time_grid();
    let steps = tg.n_steps as f64;
    let wandering: f64 = rec
        .points
        .iter()
        .map(|p| {
            let neighbour = if p.diverged {
                (p.t_star / tg.h).round()
            } else {
                steps
            };
            steps + neighbour
        })
        .sum();
    let _ = writeln!(
        o,
        "\nCost in RK4 steps of the state (a step of state and tangent counts as 2), all points:\n"
    );
    let _ = writeln!(
        o,
        "| indicator | RK4 steps | against the wandering verdict |\n|---|---|---|"
    );
    let _ = writeln!(
        o,
        "| wandering (reference, then the neighbour until it diverges) | {wandering:.3e} | 1 |"
    );
    if ind.lyapunov.is_some() {
        let l = 2.0 * steps * n as f64;
        let _ = writeln!(
            o,
            "| Lyapunov, variational | {l:.3e} | {:.2} |",
            l / wandering
        );
        if rec.config.method() == Method::Rk4 {
            let t = 2.0 * 2.0 * steps * n as f64;
            let _ = writeln!(
                o,
                "| Lyapunov, two-trajectory at both d0 | {t:.3e} | {:.2} |",
                t / wandering
            );
        }
    }
    if let Some(z) = ind.zero_one {
        let period = 2.0 * std::f64::consts::PI / rec.config.model.omega;
        let t1 = tg.t(tg.k_transient);
        let obs = ((t1 + (z.periods as f64 + 1.0) * period) / tg.h).round() * n as f64;
        let _ = writeln!(
            o,
            "| 0-1 test (its own observation) | {obs:.3e} | {:.2} |",
            obs / wandering
        );
    }
    let _ = writeln!(o, "\nThe paper's claim that the wandering method needs much less computation than Lyapunov exponents is measured here in steps; wall times are in the README's performance table.");
}

/// Under `rk4`, the two-trajectory exponent's dependence on d0 at regular sticking points.
fn two_trajectory_artefact(o: &mut String, rec: &Recorded, ind: &Indicators) {
    let n = rec.points.len();
    let sticking: Vec<&PointMsg> = rec
        .points
        .iter()
        .filter(|p| {
            p.class == crate::classify::Class::Regular
                && p.stick_fraction > 0.0
                && p.lyapunov_d0_small.is_some()
        })
        .collect();
    let show: Vec<&PointMsg> = (0..sticking.len().min(8))
        .map(|m| sticking[m * sticking.len() / sticking.len().min(8)])
        .collect();
    let _ = writeln!(o, "\n### The two-trajectory artefact at sticking points\n");
    let _ = writeln!(
        o,
        "With sgn() in a fixed step two trajectories d0 apart that straddle v = v* feel friction forces 2 eps T0 apart, so the two-trajectory exponent picks up stretching from chattering and depends on d0. Regular points whose reference changes the sign of y in the window (the rk4 stick proxy), {} of {}; {} shown:\n",
        sticking.len(),
        n,
        show.len()
    );
    let _ = writeln!(o, "| i | j | v* | gamma | stick proxy | variational | two-trajectory, small d0 | two-trajectory, large d0 |\n|---|---|---|---|---|---|---|---|");
    for p in show {
        let _ = writeln!(
            o,
            "| {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} |",
            p.i,
            p.j,
            super::coord(p.v_star),
            super::coord(p.gamma),
            p.stick_fraction,
            p.lyapunov.unwrap_or(f64::NAN),
            p.lyapunov_d0_small.unwrap_or(f64::NAN),
            p.lyapunov_d0_large.unwrap_or(f64::NAN)
        );
    }
    let (above_small, above_large, all): (usize, usize, usize) =
        sticking.iter().fold((0, 0, 0), |(a, b, c), p| {
            let thr = ind.lyapunov.expect("checked").threshold;
            (
                a + usize::from(p.lyapunov_d0_small.is_some_and(|x| x > thr)),
                b + usize::from(p.lyapunov_d0_large.is_some_and(|x| x > thr)),
                c + 1,
            )
        });
    let _ = writeln!(
        o,
        "\nOf these {all} regular sticking points, the two-trajectory exponent is above the threshold at {above_small} with the small d0 and at {above_large} with the large one."
    );
}

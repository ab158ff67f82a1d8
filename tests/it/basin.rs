//! The uncertainty exponent against known answers: a smooth (half-plane) boundary, a
//! middle-thirds Cantor boundary, and the oscillator whose basin boundary is the saddle's
//! stable manifold; and the attractors of the unforced two-well oscillator.

use stickslip::attractor::PeriodRule;
use stickslip::basin::uncertainty::{draw_starts, fit, probes, uncertain};
use stickslip::basin::{settle_batch, Attractors, Well};
use stickslip::classify::{Problem, Wandering, LANES};
use stickslip::integrate::{Method, TimeGrid};
use stickslip::model::{Model, Point};

/// The exponent and its interval for a final-state function over `[0,1] x [0,1]`.
fn exponent(final_state: impl Fn(f64, f64) -> u32, epsilons: &[f64], n: usize) -> (f64, f64, f64) {
    let starts = draw_starts(3, n, (0.0, 1.0), (0.0, 1.0));
    let finals: Vec<u32> = probes(&starts, epsilons)
        .iter()
        .map(|&(x, v)| final_state(x, v))
        .collect();
    let f = fit(&uncertain(&finals, epsilons.len()), epsilons, 1);
    let (lo, hi) = f.interval.expect("an interval");
    (f.exponent.expect("an exponent"), lo, hi)
}

#[test]
fn a_half_plane_boundary_has_exponent_one() {
    let eps = [1e-1, 3e-2, 1e-2, 3e-3, 1e-3];
    let (a, lo, hi) = exponent(|x, _| u32::from(x > 0.37), &eps, 20000);
    assert!(lo <= 1.0 && 1.0 <= hi, "alpha = {a} in [{lo}, {hi}]");
    assert!((a - 1.0).abs() < 0.05, "alpha = {a}");
    assert!(hi - lo < 0.2, "a usable interval: [{lo}, {hi}]");
}

/// The level at which x first falls into a removed middle third, mod 2: a final state
/// whose boundary is the middle-thirds Cantor set.
fn cantor(x: f64) -> u32 {
    let mut y = x;
    for level in 0..60 {
        let d = (3.0 * y).floor();
        if d == 1.0 {
            return level % 2;
        }
        y = 3.0 * y - d;
    }
    2
}

#[test]
fn a_cantor_boundary_has_exponent_one_minus_its_dimension() {
    let eps: Vec<f64> = (0..7).map(|k| 10f64.powf(-1.0 - 0.8 * k as f64)).collect();
    let (a, lo, hi) = exponent(|x, _| cantor(x), &eps, 20000);
    let want = 1.0 - 2f64.ln() / 3f64.ln();
    assert!(
        (a - want).abs() < 0.05,
        "alpha = {a} [{lo}, {hi}], want {want:.3}"
    );
}

#[test]
fn the_fit_uses_only_epsilons_with_enough_uncertain_starts() {
    let eps = [1e-1, 1e-2, 1e-3, 1e-6];
    let starts = draw_starts(5, 2000, (0.0, 1.0), (0.0, 1.0));
    let finals: Vec<u32> = probes(&starts, &eps)
        .iter()
        .map(|&(x, _)| u32::from(x > 0.5))
        .collect();
    let f = fit(&uncertain(&finals, eps.len()), &eps, 1);
    assert!(f.counts[3] < 20, "{:?}", f.counts);
    assert_eq!(f.used, [0, 1], "{:?}", f.counts);
    assert_eq!(
        draw_starts(5, 10, (0.0, 1.0), (0.0, 1.0)),
        starts[..10],
        "seeded"
    );
}

/// The unforced, linearly damped two-well oscillator: gamma = 0, no Coulomb part, no cubic
/// friction, alpha < 0 so that friction damps, belt at rest.
fn damped_two_well() -> (Problem, Point) {
    let model = Model {
        a: 1.0,
        b: 1.0,
        alpha: -0.3,
        beta: 0.0,
        t0: 0.0,
        omega: 2.0,
        epsilon: 1.0,
    };
    let p = Problem::new(
        model,
        TimeGrid::new(3e-3, 100.0, 50.0),
        Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        0.0,
        0.0,
    )
    .with_method(Method::Rk4Event);
    (
        p,
        Point {
            v_star: 0.0,
            gamma: 0.0,
        },
    )
}

fn finals(p: &Problem, pt: Point, starts: &[(f64, f64)], table: &mut Attractors) -> Vec<u32> {
    use rayon::prelude::*;
    let settled: Vec<_> = starts
        .par_chunks(LANES)
        .flat_map_iter(|c| settle_batch(p, pt, c, 8))
        .collect();
    settled.iter().map(|s| table.identify(s)).collect()
}

#[test]
fn the_damped_two_well_oscillator_has_two_point_attractors_and_a_smooth_boundary() {
    let (p, pt) = damped_two_well();
    let mut table = Attractors::new(PeriodRule::default(), 3.0, 0.05);
    let grid: Vec<(f64, f64)> = (0..20)
        .flat_map(|i| {
            (0..20).map(move |j| {
                (
                    -1.5 + 3.0 * (i as f64 + 0.5) / 20.0,
                    -1.0 + 2.0 * (j as f64 + 0.5) / 20.0,
                )
            })
        })
        .collect();
    let ids = finals(&p, pt, &grid, &mut table);
    assert_eq!(table.found.len(), 2, "{:?}", table.found);
    assert_eq!(table.unbounded, 0);
    for a in &table.found {
        assert_eq!(a.period, 1, "{a:?}");
        assert!(
            (a.points[0].0.abs() - 1.0).abs() < 1e-3,
            "at x = +-1: {a:?}"
        );
        assert_ne!(a.well, Well::Both);
    }
    assert!(ids.iter().all(|&i| i == 1 || i == 2));

    let eps = [0.04, 0.02, 0.01, 0.005, 0.0025];
    let starts = draw_starts(2, 10000, (-1.5, 1.5), (-1.0, 1.0));
    let fs = finals(&p, pt, &probes(&starts, &eps), &mut table);
    assert_eq!(table.found.len(), 2);
    let f = fit(&uncertain(&fs, eps.len()), &eps, 1);
    let a = f.exponent.expect("an exponent");
    assert!((a - 1.0).abs() < 0.1, "alpha = {a}, counts {:?}", f.counts);
    let (lo, hi) = f.interval.unwrap();
    assert!(lo < a && a < hi, "[{lo}, {hi}]");
}

pub(crate) mod kind {
    use crate::common::*;

    pub(crate) fn basin(extra: &str) -> String {
        format!(
            r#"{{
  "kind": "basin", "name": "b",
  "model": {{ "a": 1.0, "b": 1.0, "alpha": 0.3, "beta": 0.3, "t0": 0.3, "omega": 2.0, "epsilon": 1.0 }},
  "initial": {{ "x": 1.0, "v": 0.4 }},
  "integration": {{ "method": "rk4-event", "step": 0.003, "t_end": 300.0, "t_transient": 150.0 }},
  "starts": {{ "x": {{ "min": -1.5, "max": 1.5, "n": 8 }}, "v": {{ "min": -1.0, "max": 1.0, "n": 6 }} }},
  "settle": {{ "t_end": 60.0, "periods": 8 }}{extra}
}}"#
        )
    }

    #[test]
    fn a_basin_runs_reports_and_reruns_to_the_same_bytes_on_any_thread_count() {
        let d = Dir::new();
        d.write(
            "b.json",
            &basin(r#", "at": { "gamma": 0.74 }, "sweep": { "parameter": "v_star", "min": 0.0, "max": 0.22, "n": 2 }, "uncertainty": { "starts": 200, "epsilons": [0.1, 0.03] }"#),
        );
        let o = d.run(&["run", "b.json", "--threads", "1"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = d.run(&["report", "b.json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let report = d.read("reports/b/report.md");
        let csv = String::from_utf8(d.read("reports/b/basins.csv")).unwrap();
        // Two values drawn (the default for 2 values: first, middle, last), 48 starts each.
        assert_eq!(csv.lines().count(), 1 + 2 * 48, "{csv}");
        assert!(csv.starts_with("k,value,i,j,x0,v0,attractor,well\n"));
        let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(
            &first[..6],
            ["1", "0.11", "0", "0", "-1.3125", "-0.8333333333333334"]
        );
        for f in [
            "basins.svg",
            "attractors.csv",
            "uncertainty.csv",
            "uncertainty.svg",
        ] {
            assert!(d.path().join("reports/b").join(f).exists(), "{f}");
        }
        let key = stdout(&d.run(&["key", "b.json"])).trim().to_string();
        let mcap = format!("results/{key}.mcap");
        let one = d.read(&mcap);
        let o = d.run(&["run", "b.json"]);
        assert!(stderr(&o).contains("no integration"), "{}", stderr(&o));
        let o = d.run(&["run", "b.json", "--force", "--threads", "2"]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(d.read(&mcap), one, "1 and 2 threads write the same record");
        let o = d.run(&["report", "b.json"]);
        assert!(o.status.success());
        assert_eq!(d.read("reports/b/report.md"), report);
        let o = d.run(&["inspect", &mcap]);
        let text = stdout(&o);
        assert!(
            text.contains("/stickslip/basin") && text.contains("/stickslip/uncertainty"),
            "{text}"
        );
    }

    #[test]
    fn bad_basin_manifests_are_named_and_write_nothing() {
        let cases = [
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "starts": { "x": { "min": 1.0, "max": 1.0, "n": 4 }, "v": { "min": -1.0, "max": 1.0, "n": 4 } }"#,
                "starts.x.max",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "starts": { "x": { "min": 1.0, "max": -1.0, "n": 4 }, "v": { "min": -1.0, "max": 1.0, "n": 4 } }"#,
                "starts.x.max",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "starts": { "x": { "min": -1.0, "max": 1.0, "n": 0 }, "v": { "min": -1.0, "max": 1.0, "n": 4 } }"#,
                "starts.x.n",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "sweep": { "parameter": "gamma", "min": 0.5, "max": 0.8, "n": 3 }"#,
                "at.gamma",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "starts": 500, "epsilons": [0.1, -0.01] }"#,
                "uncertainty.epsilons[1]",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "starts": 500, "epsilons": [0.01, 0.1] }"#,
                "uncertainty.epsilons[1]",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "starts": 10, "epsilons": [0.1, 0.01] }"#,
                "uncertainty.starts",
            ),
            (r#", "at": { "v_star": 0.11 }"#, "at.gamma"),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "settle": { "t_end": 60.0, "periods": 1 }"#,
                "settle.periods",
            ),
        ];
        for (extra, field) in cases {
            let d = Dir::new();
            // A later key replaces the same key of the base text.
            let mut text = basin(extra);
            if extra.contains("\"starts\": { \"x\"") {
                text = text.replacen(
                    r#""starts": { "x": { "min": -1.5, "max": 1.5, "n": 8 }, "v": { "min": -1.0, "max": 1.0, "n": 6 } },"#,
                    "",
                    1,
                );
            }
            if extra.contains("\"settle\"") {
                text = text.replacen(
                    r#",
  "settle": { "t_end": 60.0, "periods": 8 }"#,
                    "",
                    1,
                );
            }
            d.write("b.json", &text);
            let o = d.run(&["run", "b.json"]);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{field}: {e}");
            assert!(e.contains("b.json") && e.contains(field), "{field}: {e}");
            assert!(
                !d.path().join("results").exists(),
                "{field}: nothing written"
            );
        }
    }
}

//! The uncertainty exponent against known answers: a smooth (half-plane) boundary, a
//! middle-thirds Cantor boundary, and the oscillator whose basin boundary is the saddle's
//! stable manifold; and the attractors of the unforced two-well oscillator.

use stickslip::attractor::PeriodRule;
use stickslip::basin::entropy::{ball_test, basin_entropy, Verdict};
use stickslip::basin::uncertainty::{estimate, Design, Estimate};
use stickslip::basin::{settle_batch, Attractors, Matching, Status, Well, Windows, UNSETTLED};
use stickslip::classify::{Problem, Wandering, LANES};
use stickslip::integrate::{Method, TimeGrid};
use stickslip::model::{Model, Point};

fn design(epsilon_max: f64, decades: usize, min_uncertain: u64, budget: u64) -> Design {
    Design {
        epsilon_max,
        decades,
        min_uncertain,
        budget,
        seed: 3,
    }
}

/// The estimate for a final-state function over `[0,1] x [0,1]`.
fn exponent_of(final_state: impl Fn(f64, f64) -> u32, d: &Design) -> Estimate {
    estimate(d, (0.0, 1.0), (0.0, 1.0), &mut |pts: &[(f64, f64)]| {
        pts.iter().map(|&(x, v)| final_state(x, v)).collect()
    })
}

#[test]
fn a_half_plane_boundary_has_exponent_one() {
    let e = exponent_of(|x, _| u32::from(x > 0.37), &design(0.01, 3, 100, 1_000_000));
    let a = e.exponent.expect("an exponent");
    let (lo, hi) = e.interval.expect("an interval");
    assert!(lo <= 1.0 && 1.0 <= hi, "alpha = {a} in [{lo}, {hi}]");
    assert!((a - 1.0).abs() < 0.01, "alpha = {a}");
    assert!(
        hi - lo < 0.05,
        "an interval that tells 1 from 0.9: [{lo}, {hi}]"
    );
    assert!(
        e.used.iter().all(|&u| u),
        "every epsilon in the fit: {:?}",
        e.uncertain
    );
    assert!(e.uncertain.iter().all(|&c| c >= 100), "{:?}", e.uncertain);
}

/// Two partitions read from the same lines: a relabelling of a partition gets its estimate
/// to the bit; a coarser one (two of three strips merged) gets its own boundary's exponent,
/// and both are unbiased with marks from either.
#[test]
fn partitions_read_together_keep_their_own_exponents() {
    use stickslip::basin::uncertainty::estimate_partitions;
    let d = design(0.01, 3, 100, 1_000_000);
    let strips = |x: f64| u32::from(x > 0.3) + u32::from(x > 0.6 + 0.1 * x * x);
    let [fine, relabelled] = estimate_partitions::<2>(&d, (0.0, 1.0), (0.0, 1.0), &mut |pts| {
        pts.iter()
            .map(|&(x, _)| [strips(x), 7 - strips(x)])
            .collect()
    });
    assert_eq!(fine, relabelled);
    let [fine, coarse] = estimate_partitions::<2>(&d, (0.0, 1.0), (0.0, 1.0), &mut |pts| {
        pts.iter()
            .map(|&(x, _)| [strips(x), u32::from(x > 0.3)])
            .collect()
    });
    for e in [&fine, &coarse] {
        let (lo, hi) = e.interval.expect("an interval");
        assert!(lo <= 1.0 && 1.0 <= hi && hi - lo < 0.05, "[{lo}, {hi}]");
        assert!(e.uncertain.iter().all(|&c| c >= 100), "{:?}", e.uncertain);
    }
    // The coarse partition has one boundary of the two: about half the uncertain fraction.
    let ratio = coarse.fraction[0] / fine.fraction[0];
    assert!((0.4..0.6).contains(&ratio), "{ratio}");
}

/// A boundary at x = 0.37 + 0.2 sin(6 v): smooth but not straight, met by the lines at
/// every angle.
#[test]
fn a_curved_smooth_boundary_has_exponent_one() {
    let e = exponent_of(
        |x, v| u32::from(x > 0.37 + 0.2 * (6.0 * v).sin()),
        &design(0.01, 3, 100, 1_000_000),
    );
    let (lo, hi) = e.interval.expect("an interval");
    assert!(lo <= 1.0 && 1.0 <= hi && hi - lo < 0.1, "[{lo}, {hi}]");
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
    let e = exponent_of(|x, _| cantor(x), &design(0.01, 4, 100, 400_000));
    let a = e.exponent.expect("an exponent");
    let (lo, hi) = e.interval.expect("an interval");
    let want = 1.0 - 2f64.ln() / 3f64.ln();
    // The set's lacunarity makes ln f oscillate about its line with period ln 3, which the
    // interval does not cover: the exponent is asked to within 0.05, as before.
    assert!(
        (a - want).abs() < 0.05,
        "alpha = {a} [{lo}, {hi}], want {want:.3}"
    );
    assert!(hi < 0.9, "told apart from a smooth boundary: [{lo}, {hi}]");
}

/// Two equal ends hide structure: thin stripes of another attractor, narrower than level
/// 0's spacing, found only by refining quiet cells. Without the weights f would be
/// biased low by a factor of about 32.
#[test]
fn structure_between_equal_ends_is_found_and_weighted() {
    // Stripes of width 1e-3 every 0.1 in x.
    let stripes = |x: f64, _: f64| u32::from((x * 10.0).fract() < 0.01);
    let e = exponent_of(stripes, &design(0.01, 3, 400, 4_000_000));
    // Each stripe has two edges; a start within eps of either, eps below the width, is
    // uncertain: f = 2 * 2 eps * 10 per unit length.
    let eps = e.epsilons[e.epsilons.len() - 1];
    let want = 40.0 * eps;
    let got = e.fraction[e.fraction.len() - 1];
    assert!(
        0.6 < got / want && got / want < 1.6,
        "f({eps}) = {got}, want {want} ({:?})",
        e.uncertain
    );
}

#[test]
fn the_estimate_is_seeded_and_stops_at_its_budget() {
    let f = |x: f64, _: f64| u32::from(x > 0.5);
    let a = exponent_of(f, &design(0.01, 3, 100, 1_000_000));
    assert_eq!(
        a,
        exponent_of(f, &design(0.01, 3, 100, 1_000_000)),
        "seeded"
    );
    let small = exponent_of(f, &design(0.01, 5, 1_000_000, 2000));
    assert!(
        small.trajectories < 2000 + 4 * 2000,
        "stops after the batch that spends its budget: {}",
        small.trajectories
    );
    assert!(small.uncertain.iter().any(|&c| c < 1_000_000));
    // Epsilons with fewer uncertain starts than asked stay out of the fit.
    let mid = exponent_of(f, &design(0.01, 3, 500, 3000));
    for (e, &used) in mid.used.iter().enumerate() {
        assert_eq!(used, mid.uncertain[e] >= 500, "{:?}", mid.uncertain);
    }
}

#[test]
fn pairs_with_an_unsettled_member_are_not_uncertain() {
    // Left of 0.5 attractor 1, right of it unsettled: no pair counts.
    let e = exponent_of(
        |x, _| if x < 0.5 { 1 } else { UNSETTLED },
        &design(0.01, 3, 100, 20_000),
    );
    assert!(e.uncertain.iter().all(|&c| c == 0), "{:?}", e.uncertain);
    assert!(e.exponent.is_none());
    assert!(e.unsettled > 0);
}

fn grid_of(n: usize, f: impl Fn(f64, f64) -> u32) -> Vec<u32> {
    (0..n * n)
        .map(|i| f((i % n) as f64 / n as f64, (i / n) as f64 / n as f64))
        .collect()
}

#[test]
fn a_straight_boundary_reads_smooth_and_a_cantor_one_fractal() {
    let n = 400;
    let straight = grid_of(n, |x, v| u32::from(x + 0.3 * v > 0.6));
    let e = basin_entropy(&straight, n, n, 5);
    assert!(e.s_bb <= std::f64::consts::LN_2 && e.s_bb > 0.0, "{e:?}");
    let b = ball_test(&straight, n, n, 10, 1000, 1);
    assert_eq!(b.verdict, Verdict::Smooth, "{b:?}");

    // A Cantor-type boundary in x with three labels interleaved at every scale (with two,
    // S_bb can never pass ln 2).
    let three = |x: f64| {
        let mut y = x;
        for level in 0..60 {
            let d = (3.0 * y).floor();
            if d == 1.0 {
                return level % 3;
            }
            y = 3.0 * y - d;
        }
        3
    };
    let fractal = grid_of(n, |x, _| three(x));
    let b = ball_test(&fractal, n, n, 10, 1000, 1);
    assert_eq!(b.verdict, Verdict::Fractal, "{b:?}");
    let e = basin_entropy(&fractal, n, n, 5);
    assert!(e.s_bb > std::f64::consts::LN_2, "{e:?}");

    let empty = grid_of(n, |_, _| 1);
    assert_eq!(
        ball_test(&empty, n, n, 10, 1000, 1).verdict,
        Verdict::NoBoundary
    );
    assert_eq!(basin_entropy(&empty, n, n, 5).s_bb, 0.0);
}

/// The unforced, linearly damped two-well oscillator: gamma = 0, no Coulomb part, no cubic
/// friction, alpha < 0 so that friction damps, belt at rest; under `rk4` with h = 0.01.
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
        TimeGrid::new(1e-2, 150.0, 50.0),
        Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        0.0,
        0.0,
    )
    // Paper mode: the model has no Coulomb part, so no stick to find.
    .with_method(Method::Rk4);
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
    let w = Windows {
        periods: 8,
        t_end: 100.0,
        t_max: p.time.t(p.time.n_steps),
    };
    let m = table.matching;
    let settled: Vec<_> = starts
        .par_chunks(LANES)
        .flat_map_iter(|c| settle_batch(p, pt, c, &w, &m))
        .collect();
    settled.iter().map(|s| table.identify(s)).collect()
}

#[test]
fn the_damped_two_well_oscillator_has_two_point_attractors_and_a_smooth_boundary() {
    let (p, pt) = damped_two_well();
    let mut table = Attractors::new(Matching::new(PeriodRule::default(), 3.0, 0.05));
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
    assert_eq!(table.unsettled, 0);
    for a in &table.found {
        assert_eq!(a.reading.period, 1, "{a:?}");
        assert!(
            (a.reading.points[0].0.abs() - 1.0).abs() < 1e-3,
            "at x = +-1: {a:?}"
        );
        assert_ne!(a.reading.well, Well::Both);
    }
    assert!(ids.iter().all(|&i| i == 1 || i == 2));

    let d = design(0.03, 3, 100, 40_000);
    let e = estimate(&d, (-1.5, 1.5), (-1.0, 1.0), &mut |pts: &[(f64, f64)]| {
        finals(&p, pt, pts, &mut table)
    });
    assert_eq!(table.found.len(), 2);
    let a = e.exponent.expect("an exponent");
    let (lo, hi) = e.interval.unwrap();
    assert!(
        lo <= 1.0 && 1.0 <= hi,
        "alpha = {a} [{lo}, {hi}], counts {:?}",
        e.uncertain
    );
    assert!(hi - lo < 0.1, "[{lo}, {hi}]");
}

/// A start whose windows still disagree at t_max is unsettled, never a new attractor:
/// the damped two-well oscillator read over two early windows, while its starts still
/// spiral in; given time, the same starts settle on the two wells' rest points.
#[test]
fn a_start_that_has_not_settled_by_t_max_is_unsettled() {
    let (p, pt) = damped_two_well();
    let m = Matching::new(PeriodRule::default(), 3.0, 0.05);
    let starts = [(0.3, 0.0), (1.4, 0.1), (-0.5, 0.3)];
    // Windows of two forcing periods (pi each), the first from t = 0: the amplitude
    // falls by more than half from one window to the next.
    let early = Windows {
        periods: 2,
        t_end: 9.6,
        t_max: 9.6,
    };
    let out = settle_batch(&p, pt, &starts, &early, &m);
    assert!(out.iter().all(|s| s.status == Status::Unsettled), "{out:?}");
    let mut table = Attractors::new(m);
    assert!(out.iter().all(|s| table.identify(s) == UNSETTLED));
    assert!(table.found.is_empty());
    assert_eq!(table.unsettled, 3);
    let later = Windows {
        t_max: 100.0,
        ..early
    };
    let out = settle_batch(&p, pt, &starts, &later, &m);
    assert!(out.iter().all(|s| s.status == Status::Settled), "{out:?}");
}
/// A start that leaves the bounds is unbounded, never unsettled or settled, and the starts
/// beside it in its batch settle as they do alone: one start beyond the bound from the
/// first step, one that the cubic spring throws out within a few steps.
#[test]
fn a_start_that_leaves_the_bounds_is_unbounded_and_its_batch_settles_as_alone() {
    let (p, pt) = damped_two_well();
    let m = Matching::new(PeriodRule::default(), 3.0, 0.05);
    let w = Windows {
        periods: 2,
        t_end: 100.0,
        t_max: 100.0,
    };
    let settling = [(0.3, 0.0), (1.4, 0.1), (-0.5, 0.3)];
    let starts = [
        settling[0],
        (2e6, 0.0),
        settling[1],
        (500.0, 0.0),
        settling[2],
    ];
    let out = settle_batch(&p, pt, &starts, &w, &m);
    assert_eq!(out[1].status, Status::Unbounded, "{:?}", out[1]);
    assert_eq!(out[3].status, Status::Unbounded, "{:?}", out[3]);
    let alone: Vec<_> = settling
        .iter()
        .map(|&s| settle_batch(&p, pt, &[s], &w, &m).remove(0))
        .collect();
    assert_eq!(
        [&out[0], &out[2], &out[4]],
        [&alone[0], &alone[1], &alone[2]]
    );
    assert!(
        alone.iter().all(|s| s.status == Status::Settled),
        "{alone:?}"
    );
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
  "settle": {{ "t_end": 30.0, "periods": 3, "t_max": 40.0 }}{extra}
}}"#
        )
    }

    #[test]
    fn a_basin_runs_reports_and_reruns_to_the_same_bytes_on_any_thread_count() {
        let d = Dir::new();
        d.write(
            "b.json",
            &basin(r#", "at": { "gamma": 0.5 }, "sweep": { "parameter": "v_star", "min": 0.0, "max": 0.22, "n": 2 }, "uncertainty": { "epsilon_max": 0.03, "budget": 600, "min_uncertain": 5 }"#),
        );
        let o = d.run(&["run", "b.json", "--threads", "1"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = d.run(&["report", "b.json"]);
        assert!(o.status.success(), "{}", stderr(&o));
        let report = d.read("reports/b/report.md");
        let csv = String::from_utf8(d.read("reports/b/basins.csv")).unwrap();
        // Two values drawn (the default for 2 values: first, middle, last), 48 starts each.
        assert_eq!(csv.lines().count(), 1 + 2 * 48, "{csv}");
        assert!(csv.starts_with("k,value,i,j,x0,v0,attractor,well,well_partition\n"));
        let first: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(
            &first[..6],
            ["1", "0.11", "0", "0", "-1.3125", "-0.8333333333333334"]
        );
        for f in [
            "basins.svg",
            "wells.svg",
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
            text.contains("/stickslip/basin")
                && text.contains("/stickslip/uncertainty")
                && text.contains("/stickslip/well_uncertainty"),
            "{text}"
        );
        // Both partitions' rows, each value once in each.
        let u = String::from_utf8(d.read("reports/b/uncertainty.csv")).unwrap();
        let rows: Vec<&str> = u
            .lines()
            .skip(1)
            .map(|l| l.split(',').next().unwrap())
            .collect();
        assert_eq!(rows, ["attractors", "attractors", "wells", "wells"], "{u}");
    }

    /// v* = 0.11, gamma = 0.5: one period-1 cycle in each well and no unsettled start, so the
    /// well partition is the attractor partition relabelled, and every number of the one
    /// is the other's to the bit.
    #[test]
    fn one_attractor_per_well_gives_both_partitions_the_same_numbers() {
        use stickslip::experiment::basin::{compute, Partition};
        use stickslip::experiment::Figure;
        use stickslip::kinds::basin::Basin;
        let d = Dir::new();
        d.write(
            "b.json",
            // Settled as the shipped basins are: windows of 16 periods from t = 300.
            &basin(r#", "at": { "v_star": 0.11, "gamma": 0.5 }, "uncertainty": { "epsilon_max": 0.03, "budget": 600, "min_uncertain": 5 }"#)
                .replace(r#""t_end": 30.0, "periods": 3, "t_max": 40.0"#, r#""t_end": 300.0, "periods": 16"#),
        );
        let c = Figure::<Basin>::load(&d.path().join("b.json"))
            .expect("a basin manifest")
            .config;
        let b = compute(&c, 1, &|_| {});
        let a = &b.attractors;
        assert_eq!(a.id.len(), 2, "{a:?}");
        assert_eq!((a.unsettled, a.unbounded), (0, 0), "{a:?}");
        let mut wells = a.well.clone();
        wells.sort();
        assert_eq!(wells, ["left", "right"], "{a:?}");
        // A relabelling: each attractor's starts all in one well, a different one each.
        let well_of = |id: u32| {
            let w: Vec<u32> = (0..b.grid.len())
                .filter(|&i| b.grid[i] == id)
                .map(|i| b.wells[i])
                .collect();
            assert!(w.windows(2).all(|p| p[0] == p[1]), "attractor {id}: {w:?}");
            w[0]
        };
        assert_ne!(well_of(1), well_of(2));
        let (mut u, w) = (
            b.uncertainty.clone().unwrap(),
            b.well_uncertainty.clone().unwrap(),
        );
        assert_eq!(
            (u.partition, w.partition),
            (Partition::Attractors, Partition::Wells)
        );
        assert!(u.fitted, "{u:?}");
        u.partition = Partition::Wells;
        assert_eq!(u, w, "the same estimate, to the bit");
        assert_eq!(
            (a.s_b, a.s_bb, a.ball_s_bb, a.ball_sigma, &a.ball_test),
            (
                a.well_s_b,
                a.well_s_bb,
                a.well_ball_s_bb,
                a.well_ball_sigma,
                &a.well_ball_test
            )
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
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "epsilon_max": 0.1 }"#,
                "uncertainty.epsilon_max",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "epsilon_max": -0.01 }"#,
                "uncertainty.epsilon_max",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "min_uncertain": 0 }"#,
                "uncertainty.min_uncertain",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "min_uncertain": 100, "budget": 50 }"#,
                "uncertainty.budget",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "uncertainty": { "decades": 2 }"#,
                "uncertainty.decades",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "settle": { "t_end": 30.0, "periods": 3, "t_max": 20.0 }"#,
                "settle.t_max",
            ),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "settle": { "t_end": 30.0, "periods": 4 }"#,
                "settle.periods",
            ),
            (r#", "at": { "v_star": 0.11 }"#, "at.gamma"),
            (
                r#", "at": { "v_star": 0.11, "gamma": 0.74 }, "settle": { "t_end": 30.0, "periods": 1 }"#,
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
  "settle": { "t_end": 30.0, "periods": 3, "t_max": 40.0 }"#,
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

/// The census at v* = 0.11, gamma = 0.775 (near a bifurcation, where starts settle
/// slowly): read with `t_end` 300 and with 600, the grid's starts find the same
/// attractors (of those holding 1% of the starts or more; the rest hold at most 1% in
/// all), and no two attractors of one census lie within the matching tolerance.
pub(crate) mod census {
    use crate::common::*;
    use stickslip::basin::{Matching, Reading, Well};
    use stickslip::experiment::basin::{compute, BasinPart};
    use stickslip::experiment::Figure;
    use stickslip::kinds::basin::Basin;

    fn census(t_end: f64) -> (BasinPart, Matching) {
        let d = Dir::new();
        d.write(
            "c.json",
            &format!(
                r#"{{
  "kind": "basin", "name": "c",
  "model": {{ "a": 1.0, "b": 1.0, "alpha": 0.3, "beta": 0.3, "t0": 0.3, "omega": 2.0, "epsilon": 1.0 }},
  "initial": {{ "x": 1.0, "v": 0.4 }},
  "integration": {{ "method": "rk4-event", "step": 0.003, "t_end": 300.0, "t_transient": 150.0 }},
  "at": {{ "v_star": 0.11, "gamma": 0.775 }},
  "starts": {{ "x": {{ "min": -1.5, "max": 1.5, "n": 30 }}, "v": {{ "min": -1.0, "max": 1.0, "n": 30 }} }},
  "settle": {{ "t_end": {t_end}, "periods": 16 }}
}}"#
            ),
        );
        let c = Figure::<Basin>::load(&d.path().join("c.json"))
            .expect("a basin manifest")
            .config;
        (compute(&c, 1, &|_| {}), c.matching())
    }

    /// The attractors that hold at least 1% of the grid's starts. A start that comes close
    /// to a weakly unstable cycle along its stable direction reads as settled on it for a
    /// while (no finite window tells a slow departure from a convergence), so a census
    /// may hold a rare attractor that a longer one does not; they must stay rare.
    fn readings(b: &BasinPart) -> Vec<Reading> {
        let a = &b.attractors;
        let n: u64 = a.grid_starts.iter().sum::<u64>() + a.grid_unsettled;
        let rare: u64 = a.grid_starts.iter().filter(|&&s| 100 * s < n).sum();
        assert!(
            100 * rare <= n,
            "rare attractors hold {rare} of {n} starts: {a:?}"
        );
        (0..a.id.len())
            .filter(|&k| 100 * a.grid_starts[k] >= n)
            .map(|k| {
                let points: Vec<(f64, f64)> = (0..a.point_attractor.len())
                    .filter(|&i| a.point_attractor[i] == a.id[k])
                    .map(|i| (a.point_x[i], a.point_v[i]))
                    .collect();
                let well = match a.well[k].as_str() {
                    "right" => Well::Right,
                    "left" => Well::Left,
                    _ => Well::Both,
                };
                // The amplitude is not in the table; the matching floor (a tenth of the
                // box) is the scale for every attractor here.
                Reading {
                    period: a.period[k] as u32,
                    well,
                    points,
                    amplitude: 0.0,
                }
            })
            .collect()
    }

    #[test]
    #[ignore = "slow tier: two censuses of 900 starts to t = 600 and beyond"]
    fn the_census_does_not_change_when_starts_are_given_twice_as_long() {
        let (short, m) = census(300.0);
        let (long, _) = census(600.0);
        let (a, b) = (readings(&short), readings(&long));
        let aperiodic_ok =
            |x: &Reading, y: &Reading| x.period == 0 && y.period == 0 && x.well == y.well;
        let same = |x: &Reading, y: &Reading| m.same(x, y) || aperiodic_ok(x, y);
        assert_eq!(
            a.len(),
            b.len(),
            "t_end 300: {:?}\nt_end 600: {:?}",
            short.attractors,
            long.attractors
        );
        for x in &a {
            assert!(b.iter().any(|y| same(x, y)), "{x:?} not in {b:?}");
        }
        for census in [&a, &b] {
            for i in 0..census.len() {
                for j in 0..i {
                    assert!(
                        !same(&census[i], &census[j]),
                        "two attractors within the tolerance: {:?} and {:?}",
                        census[i],
                        census[j]
                    );
                }
            }
        }
    }
}

/// The shipped basins-gamma manifest at v* = 0.11, gamma = 0.5 and 0.65 (below gamma_c =
/// 0.693, where an independent implementation with 16000 starts finds a smooth boundary):
/// an exponent in [0.95, 1.03], with an interval that holds 1 and tells it from 0.9; and
/// the well partition's exponent in [0.93, 1.03] there and at gamma = 0.7.
#[test]
#[ignore = "slow tier: the exponent of two values of the shipped manifest"]
fn the_shipped_sweep_finds_a_smooth_boundary_below_the_threshold() {
    use stickslip::experiment::{Figure, Kind};
    use stickslip::kinds::basin::Basin;
    let path = crate::common::root().join("experiments/basins-gamma.json");
    let mut c = Figure::<Basin>::load(&path)
        .expect("a basin manifest")
        .config;
    // Only the exponent: the grid is drawn at a value not computed here.
    c.draw = vec![13];
    for (part, gamma) in [("value-1", 0.5), ("value-7", 0.65), ("value-9", 0.7)] {
        let b = Basin::compute(&c, part, &|_| {});
        // The well partition: smooth just above gamma_c too (an independent implementation
        // with 6000 to 16000 starts: 0.987, 0.959, 0.980).
        let w = b.well_uncertainty.as_ref().expect("an exponent");
        assert!(
            (0.93..=1.03).contains(&w.uncertainty_exponent),
            "gamma = {gamma}, wells: {} [{}, {}]",
            w.uncertainty_exponent,
            w.interval_low,
            w.interval_high
        );
        if gamma > 0.69 {
            continue;
        }
        let u = b.uncertainty.expect("an exponent");
        assert!((u.gamma - gamma).abs() < 1e-9, "{}", u.gamma);
        assert!(
            (0.95..=1.03).contains(&u.uncertainty_exponent),
            "gamma = {gamma}: {}",
            u.uncertainty_exponent
        );
        // "Holds 1" at the three digits reported (a fit on an exact line can end at
        // 0.9999999999999998).
        assert!(
            u.interval_low <= 1.0 && 1.0 <= u.interval_high + 5e-4 && u.interval_low > 0.9,
            "gamma = {gamma}: [{}, {}]",
            u.interval_low,
            u.interval_high
        );
    }
}

//! The classifier against references: Fig. 3 points, and the SIMD batch against a scalar
//! reference model written from the contract alone (`common::reference`).

use crate::common::reference;

use reference::reference_verdict;
use stickslip::classify::*;
use stickslip::grid::{Axis, Grid};
use stickslip::integrate::{rk4_step, BySign, Forcing, TimeGrid};
use stickslip::model::{Model, Point};
use stickslip::replay::trace;

fn fig3_problem() -> Problem {
    Problem::new(
        Model::FIG3,
        TimeGrid::new(0.003, 300.0, 150.0),
        Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        1.0,
        0.4,
    )
}

fn fig3_grid() -> Grid {
    Grid {
        v_star: Axis { max: 1.1, n: 100 },
        gamma: Axis { max: 1.5, n: 100 },
    }
}

#[test]
fn fig3_points_classify_as_the_issue_states() {
    let p = fig3_problem();
    let g = fig3_grid();
    let at = |i, j| classify_point(&p, g.point(g.id(i, j)));
    assert_eq!(at(10, 60).class, Class::Chaotic);
    let r = at(80, 20);
    assert_eq!(r.class, Class::Regular);
    assert!((r.amplitude - 0.188128).abs() < 1e-6, "{}", r.amplitude);
    let r = at(50, 30);
    assert_eq!(r.class, Class::Regular);
    assert!((r.amplitude - 0.280506).abs() < 1e-6, "{}", r.amplitude);
}

#[test]
fn batched_kernel_agrees_with_the_scalar_reference_model() {
    let p = Problem {
        time: TimeGrid::new(0.003, 120.0, 60.0),
        ..fig3_problem()
    };
    let p = Problem::new(p.model, p.time, p.wandering, p.x0, p.v0);
    let g = fig3_grid();
    let nodes = [
        (10, 60),
        (80, 20),
        (50, 30),
        (30, 70),
        (5, 90),
        (45, 10),
        (25, 55),
        (95, 95),
    ];
    let pts: Vec<Point> = nodes.iter().map(|&(i, j)| g.point(g.id(i, j))).collect();
    let batch = classify_batch(&p, &pts, &mut Workspace::new(&p.time));
    for (n, pt) in pts.iter().enumerate() {
        let r = reference_verdict(&p, *pt);
        assert_eq!(
            batch[n].class == Class::Chaotic,
            r.chaotic,
            "node {:?}",
            nodes[n]
        );
        assert_eq!(batch[n].amplitude, r.amplitude, "node {:?}", nodes[n]);
        assert_eq!(batch[n].k_star, r.k_star, "node {:?}", nodes[n]);
    }
}

/// A neighbour that starts past the threshold diverges at the first observed sample, k1,
/// whatever k1 is: for k1 = 0, 1 and 2 here. The classifier's "not yet crossed" marker must
/// be no sample index.
#[test]
fn a_neighbour_past_the_threshold_at_the_start_diverges_at_the_first_observed_sample() {
    let g = Grid {
        v_star: Axis { max: 1.1, n: 4 },
        gamma: Axis { max: 1.5, n: 4 },
    };
    let pts: Vec<Point> = (0..g.len()).map(|id| g.point(id)).collect();
    for k1 in 0..3 {
        let h = 0.003;
        let p = Problem::new(
            Model::FIG3,
            TimeGrid::new(h, 3.0, k1 as f64 * h),
            Wandering {
                alpha: 0.001,
                delta_rel: 0.005,
            },
            1.0,
            0.4,
        );
        assert_eq!(p.time.k_transient, k1);
        let mut ws = Workspace::new(&p.time);
        for chunk in pts.chunks(LANES) {
            for (v, pt) in classify_batch(&p, chunk, &mut ws).iter().zip(chunk) {
                assert_eq!(v.class, Class::Chaotic, "k1 = {k1}, {pt:?}");
                assert_eq!(v.k_star, Some(k1), "k1 = {k1}, {pt:?}");
                assert_eq!(reference_verdict(&p, *pt).k_star, Some(k1));
            }
        }
    }
}

/// The neighbour is checked against the bound only while its point is undecided. With a
/// softening friction (beta < 0) some neighbours run away while the reference stays bounded:
/// one that leaves every bound before it diverges makes its point unbounded, one that
/// diverges first leaves its point chaotic (its batch-mates keep it stepping).
#[test]
fn a_neighbour_leaving_every_bound_counts_only_before_it_diverges() {
    let model = Model {
        beta: -0.03,
        ..Model::FIG3
    };
    let problem = |delta_rel: f64, alpha: f64| {
        Problem::new(
            model,
            TimeGrid::new(0.003, 60.0, 30.0),
            Wandering { alpha, delta_rel },
            1.0,
            0.4,
        )
    };
    let (p, reference_only, never_diverges) = (
        problem(0.005, 1.0 / 3.0),
        problem(0.0, 1.0 / 3.0),
        problem(0.005, 1e9),
    );
    let before = [(0.0385, 0.8025), (0.121, 0.84)];
    let after = [(0.066, 0.915), (0.231, 0.5775)];
    // Regular, so its batch runs to t_N after the others are decided.
    let companion = (0.011, 0.015);
    let pts: Vec<Point> = before
        .iter()
        .chain(&after)
        .chain([&companion])
        .map(|&(v_star, gamma)| Point { v_star, gamma })
        .collect();
    let mut ws = Workspace::new(&p.time);
    let verdicts = classify_batch(&p, &pts, &mut ws);
    let bounded_reference = classify_batch(&reference_only, &pts, &mut ws);
    let escapes = classify_batch(&never_diverges, &pts, &mut ws);
    assert_eq!(verdicts[pts.len() - 1].class, Class::Regular);
    for (n, pt) in pts.iter().enumerate().take(before.len() + after.len()) {
        assert_ne!(bounded_reference[n].class, Class::Unbounded, "{pt:?}");
        assert_eq!(escapes[n].class, Class::Unbounded, "{pt:?}");
        let diverged_first = n >= before.len();
        if diverged_first {
            assert_eq!(verdicts[n].class, Class::Chaotic, "{pt:?}");
            assert!(verdicts[n].k_star.is_some(), "{pt:?}");
        } else {
            let v = verdicts[n];
            assert_eq!(v.class, Class::Unbounded, "{pt:?}");
            // Nothing is measured of a point that is not valid.
            assert_eq!((v.amplitude, v.max_separation, v.k_star), (0.0, 0.0, None));
            assert_eq!((v.stick_fraction, v.stick_episodes, v.period), (0.0, 0, 0));
        }
    }
}

/// A window of no length (a transient to t_N, which the library allows and a manifest does
/// not) has no stick share: 0, not 0/0.
#[test]
fn a_window_of_no_length_has_no_stick_share() {
    let p = Problem::new(
        Model::FIG3,
        TimeGrid::new(0.003, 3.0, 3.0),
        fig3_problem().wandering,
        1.0,
        0.4,
    );
    assert_eq!(p.time.k_transient, p.time.n_steps);
    let v = classify_point(
        &p,
        Point {
            v_star: 0.5,
            gamma: 0.5,
        },
    );
    assert_eq!(v.class, Class::Regular);
    assert_eq!(v.stick_fraction, 0.0);
}

#[test]
fn a_point_gets_the_same_verdict_in_any_lane_and_batch() {
    let p = Problem::new(
        Model::FIG3,
        TimeGrid::new(0.003, 90.0, 45.0),
        fig3_problem().wandering,
        1.0,
        0.4,
    );
    let g = fig3_grid();
    let pts: Vec<Point> = (0..LANES)
        .map(|l| g.point(g.id(5 + 5 * l % 100, 10 + 3 * l)))
        .collect();
    let mut ws = Workspace::new(&p.time);
    let full = classify_batch(&p, &pts, &mut ws);
    let mut reversed: Vec<Point> = pts.clone();
    reversed.reverse();
    let back = classify_batch(&p, &reversed, &mut ws);
    for l in 0..LANES {
        assert_eq!(full[l], back[LANES - 1 - l]);
        assert_eq!(full[l], classify_batch(&p, &pts[l..=l], &mut ws)[0]);
    }
}

#[test]
fn trace_crosses_the_threshold_exactly_at_t_star() {
    let p = fig3_problem();
    let g = fig3_grid();
    let pt = g.point(g.id(10, 60));
    let v = classify_point(&p, pt);
    let k_star = v.k_star.expect("chaotic");
    let tr = trace(&p, pt, v.amplitude, 1);
    assert_eq!(tr.samples.len(), p.time.n_steps + 1);
    let thr = v.threshold(&p.wandering);
    let first = tr
        .samples
        .iter()
        .find(|s| s.k >= p.time.k_transient && (s.x - s.x_n).abs() > thr)
        .expect("diverges");
    assert_eq!(first.k, k_star);
    // Poincaré section: one strobe per forcing period after the transient.
    let period = std::f64::consts::PI;
    let expected = ((300.0 / period).floor() - (150.0 / period).ceil()) as usize + 1;
    assert_eq!(tr.strobes.len(), expected);
    assert!(tr.strobes.iter().all(|s| s.t >= 150.0 && s.t <= 300.0));
}

#[test]
fn a_blow_up_is_unbounded_not_chaotic() {
    // b < 0 is refused by manifests, but the kernel must still flag a diverging state.
    let m = Model {
        b: -1.0,
        ..Model::FIG3
    };
    let p = Problem::new(
        m,
        TimeGrid::new(0.003, 30.0, 15.0),
        fig3_problem().wandering,
        1.0,
        0.4,
    );
    let v = classify_point(
        &p,
        Point {
            v_star: 0.1,
            gamma: 0.5,
        },
    );
    assert_eq!(v.class, Class::Unbounded);
    assert!(v.amplitude.is_finite() && v.k_star.is_none());
}

#[test]
fn verdicts_with_blow_ups_do_not_depend_on_the_batch() {
    // beta < 0 pumps energy in, so some points blow up. Each point's
    // verdict alone must equal its verdict inside a batch of longer-running points.
    let m = Model {
        beta: -0.3,
        ..Model::FIG3
    };
    let p = Problem::new(
        m,
        TimeGrid::new(0.003, 60.0, 1.0),
        fig3_problem().wandering,
        1.0,
        0.4,
    );
    let g = fig3_grid();
    let pts: Vec<Point> = (0..LANES)
        .map(|l| g.point(g.id(1 + 3 * l, 5 + 2 * l)))
        .collect();
    let batch = classify_batch(&p, &pts, &mut Workspace::new(&p.time));
    let classes: std::collections::BTreeSet<_> = batch.iter().map(|v| v.class.as_str()).collect();
    for (l, pt) in pts.iter().enumerate() {
        assert_eq!(batch[l], classify_point(&p, *pt), "lane {l}");
    }
    assert!(classes.len() >= 2, "the case mixes verdicts: {classes:?}");
}

/// Each stroboscopic sample is the state at t = 2 pi m / omega: a partial RK4 step from the
/// grid sample at or before it (docs/numerics.md), for the reference and the neighbour,
/// the last one at t_N included.
#[test]
fn each_strobe_is_a_partial_step_from_the_sample_before_it() {
    let p = fig3_problem();
    let g = fig3_grid();
    for (i, j) in [(10, 60), (80, 20)] {
        let pt = g.point(g.id(i, j));
        let v = classify_point(&p, pt);
        let tr = trace(&p, pt, v.amplitude, 1);
        let period = 2.0 * std::f64::consts::PI / p.model.omega;
        assert!(!tr.strobes.is_empty());
        for s in &tr.strobes {
            assert_eq!(s.t, s.m as f64 * period);
            let k = tr
                .samples
                .iter()
                .rposition(|a| a.t <= s.t)
                .expect("a sample before");
            let a = &tr.samples[k];
            assert!(k == p.time.n_steps || s.t < tr.samples[k + 1].t);
            for (state, strobe) in [((a.x, a.v), (s.x, s.v)), ((a.x_n, a.v_n), (s.x_n, s.v_n))] {
                let (x, v) = reference::rk4(&p.model, pt, state, a.t, s.t - a.t);
                assert!(
                    (x - strobe.0).abs() < 1e-12 && (v - strobe.1).abs() < 1e-12,
                    "({i}, {j}) strobe {}: ({}, {}) against ({x}, {v})",
                    s.m,
                    strobe.0,
                    strobe.1
                );
            }
        }
    }
}

/// A state is out of bounds when either coordinate is past [`BOUND`] (or not a number),
/// not only both: a start past it in x alone or in v alone is unbounded at once, on a grid
/// of one sample, before any step could carry the other coordinate past it too.
#[test]
fn a_start_past_the_bound_in_one_coordinate_is_unbounded() {
    let w = fig3_problem().wandering;
    let pt = Point {
        v_star: 0.1,
        gamma: 0.5,
    };
    let at = |x0: f64, v0: f64| {
        let p = Problem::new(Model::FIG3, TimeGrid::new(0.003, 0.0, 0.0), w, x0, v0);
        classify_point(&p, pt).class
    };
    assert_eq!(at(1.0, 0.4), Class::Regular);
    assert_eq!(at(0.5 * BOUND, -0.5 * BOUND), Class::Regular);
    assert_eq!(at(2.0 * BOUND, 0.4), Class::Unbounded);
    assert_eq!(at(-2.0 * BOUND, 0.4), Class::Unbounded);
    assert_eq!(at(1.0, 2.0 * BOUND), Class::Unbounded);
    assert_eq!(at(1.0, -2.0 * BOUND), Class::Unbounded);
    assert_eq!(at(f64::NAN, 0.4), Class::Unbounded);
}

/// A strobe that falls exactly on a grid time is that grid sample, bit for bit (it is taken
/// at its own step, not by a partial step from the one before). With omega = 2 pi the
/// strobes fall at t = m, and with h = 0.1 the grid times 10 * 0.1 and 20 * 0.1 are
/// exactly 1 and 2.
#[test]
fn a_strobe_on_a_grid_time_is_that_sample() {
    let m = Model {
        omega: 2.0 * std::f64::consts::PI,
        ..Model::FIG3
    };
    let p = Problem::new(
        m,
        TimeGrid::new(0.1, 20.0, 0.0),
        fig3_problem().wandering,
        1.0,
        0.4,
    );
    let pt = Point {
        v_star: 0.11,
        gamma: 0.9,
    };
    let v = classify_point(&p, pt);
    let tr = trace(&p, pt, v.amplitude, 1);
    let mut on_grid = 0;
    for s in &tr.strobes {
        if let Some(a) = tr.samples.iter().find(|a| a.t == s.t) {
            on_grid += 1;
            let same = [(a.x, s.x), (a.v, s.v), (a.x_n, s.x_n), (a.v_n, s.v_n)];
            assert!(
                same.iter().all(|(a, b)| a.to_bits() == b.to_bits()),
                "strobe {} at t = {}: {same:?}",
                s.m,
                s.t
            );
        }
    }
    assert!(on_grid >= 3, "t = 0, 1 and 2 are grid times ({on_grid})");
}

/// Paper mode's stick proxy written out (docs/numerics.md §6): over the steps `k_1..N` of
/// the observed window, the share of time of the steps over which `y = v - v*` changes sign
/// or is zero, and the runs of such steps (one under way at `k_1` counts from there).
fn stick_proxy(p: &Problem, pt: Point) -> (f64, u32) {
    let tg = &p.time;
    let f = Forcing::new(p.model.omega, tg);
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut steps, mut runs, mut in_run) = (0usize, 0u32, false);
    for k in 0..tg.n_steps {
        let y = v - pt.v_star;
        (x, v) = rk4_step(
            &p.model,
            BySign,
            pt.v_star,
            pt.gamma,
            x,
            v,
            tg.h,
            f.stage(k),
        );
        let flag = k >= tg.k_transient && y * (v - pt.v_star) <= 0.0;
        steps += usize::from(flag);
        runs += u32::from(flag && !in_run);
        in_run = flag;
    }
    let window = tg.t(tg.n_steps) - tg.t(tg.k_transient);
    (steps as f64 * tg.h / window, runs)
}

/// The batch's paper-mode stick share and episodes are the proxy written out, bit for bit,
/// with and without a transient, on a row of Fig. 3 points where some stick and some not.
#[test]
fn paper_mode_counts_the_steps_across_y_0_in_the_window_as_its_stick_proxy() {
    let g = fig3_grid();
    let pts: Vec<Point> = (0..LANES)
        .map(|n| g.point(g.id(3 * n, 90 - 2 * n)))
        .collect();
    for t_transient in [0.0, 30.0, 30.0 + 0.003] {
        let p = Problem::new(
            Model::FIG3,
            TimeGrid::new(0.003, 60.0, t_transient),
            fig3_problem().wandering,
            1.0,
            0.4,
        );
        let batch = classify_batch(&p, &pts, &mut Workspace::new(&p.time));
        let mut sticking = 0;
        for (v, pt) in batch.iter().zip(&pts) {
            let want = stick_proxy(&p, *pt);
            assert_eq!(
                (v.stick_fraction, v.stick_episodes),
                want,
                "{pt:?} t_transient {t_transient}"
            );
            sticking += usize::from(want.1 > 1);
        }
        assert!(
            sticking > 5,
            "{sticking} of {LANES} points with 2 or more runs"
        );
    }
    // A step that ends exactly on the belt counts ("or is zero"). Without friction the
    // trajectory does not depend on v*, so v* can be put on the velocity the first step
    // ends with, below the start.
    let m = Model {
        epsilon: 0.0,
        ..Model::FIG3
    };
    let p = Problem::new(
        m,
        TimeGrid::new(0.003, 3.0, 0.0),
        fig3_problem().wandering,
        1.0,
        0.4,
    );
    let f = Forcing::new(m.omega, &p.time);
    let v_star = rk4_step(&m, BySign, 0.0, 0.5, 1.0, 0.4, 0.003, f.stage(0)).1;
    assert!(v_star < 0.4);
    let pt = Point { v_star, gamma: 0.5 };
    let (fraction, episodes) = stick_proxy(&p, pt);
    assert!(fraction > 0.0 && episodes >= 1, "{fraction} {episodes}");
    let v = classify_point(&p, pt);
    assert_eq!((v.stick_fraction, v.stick_episodes), (fraction, episodes));
}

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
    let mut table = Attractors::new(PeriodRule::default(), 3.0);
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

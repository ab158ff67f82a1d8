//! The 0-1 test: K is the median of K_c, K_c the correlation of the modified displacement
//! with the lag up to N/10, c drawn over (pi/5, 4 pi/5).

use stickslip::indicators::zero_one;

const PI: f64 = std::f64::consts::PI;

/// `K_c` written out plainly (Gottwald and Melbourne 2009, modified mean square
/// displacement, correlation with the lag) with `n_cut` given.
fn k_c_plain(phi: &[f64], c: f64, n_cut: usize) -> f64 {
    let n = phi.len();
    let p = |j: usize| {
        (0..j)
            .map(|i| phi[i] * ((i + 1) as f64 * c).cos())
            .sum::<f64>()
    };
    let q = |j: usize| {
        (0..j)
            .map(|i| phi[i] * ((i + 1) as f64 * c).sin())
            .sum::<f64>()
    };
    let (ps, qs): (Vec<f64>, Vec<f64>) = (0..=n).map(|j| (p(j), q(j))).unzip();
    let mean = phi.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = (1..=n_cut)
        .map(|s| {
            let m = (1..=n - s)
                .map(|j| (ps[j + s] - ps[j]).powi(2) + (qs[j + s] - qs[j]).powi(2))
                .sum::<f64>()
                / (n - s) as f64;
            m - mean * mean * (1.0 - (s as f64 * c).cos()) / (1.0 - c.cos())
        })
        .collect();
    let lags: Vec<f64> = (1..=n_cut).map(|s| s as f64).collect();
    let (ml, md) = (
        lags.iter().sum::<f64>() / n_cut as f64,
        d.iter().sum::<f64>() / n_cut as f64,
    );
    let cov: f64 = lags.iter().zip(&d).map(|(a, b)| (a - ml) * (b - md)).sum();
    let va: f64 = lags.iter().map(|a| (a - ml).powi(2)).sum();
    let vb: f64 = d.iter().map(|b| (b - md).powi(2)).sum();
    cov / (va * vb).sqrt()
}

/// `n` iterates of the logistic map at r = 3.9 from 0.3: a chaotic observable.
pub(super) fn logistic(n: usize) -> Vec<f64> {
    let mut x = 0.3;
    (0..n)
        .map(|_| {
            x = 3.9 * x * (1.0 - x);
            x
        })
        .collect()
}

/// A periodic observable whose frequency lies inside the c interval: K_c is near 1 for c
/// near the resonance and near 0 elsewhere, so K_c differ widely across c.
fn resonant(n: usize) -> Vec<f64> {
    (0..n).map(|j| (1.0 * j as f64).cos() + 0.3).collect()
}

#[test]
fn k_is_the_median_of_k_c_not_their_mean() {
    // Mutant: the mean of K_c for the median.
    let phi = resonant(1000);
    let cs = [0.99, 1.0, 1.01, 1.02, 1.6, 2.0, 2.4];
    let mut ks: Vec<f64> = cs.iter().map(|&c| zero_one::k_c(&phi, c)).collect();
    let mean = ks.iter().sum::<f64>() / ks.len() as f64;
    ks.sort_by(f64::total_cmp);
    let k = zero_one::k_median(&phi, &cs);
    assert_eq!(k, ks[3], "odd count: the middle K_c ({ks:?})");
    assert!(
        (mean - k).abs() > 0.1,
        "this input parts mean ({mean}) and median ({k})"
    );
    let even = &cs[..6];
    let mut ks: Vec<f64> = even.iter().map(|&c| zero_one::k_c(&phi, c)).collect();
    ks.sort_by(f64::total_cmp);
    assert_eq!(zero_one::k_median(&phi, even), 0.5 * (ks[2] + ks[3]));
}

#[test]
fn k_c_takes_lags_up_to_a_tenth_of_the_observation() {
    // Mutants: another n_cut, another displacement or correlation.
    let phi = logistic(400);
    for c in [0.7, 1.3, 2.2] {
        let ours = zero_one::k_c(&phi, c);
        let plain = k_c_plain(&phi, c, 40);
        assert!(
            (ours - plain).abs() < 1e-9,
            "c = {c}: {ours} against {plain}"
        );
        for other in [39, 41] {
            let k = k_c_plain(&phi, c, other);
            assert!((k - plain).abs() > 1e-6, "n_cut = {other} must differ: {k}");
        }
    }
}

#[test]
fn c_is_drawn_over_the_whole_interval_pi_5_to_4_pi_5() {
    // Mutants: another end of the interval, another scale.
    let cs = zero_one::c_values(7, 20000);
    let (lo, hi) = cs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &c| {
            (a.min(c), b.max(c))
        });
    assert!(lo > PI / 5.0 && hi < 4.0 * PI / 5.0, "{lo} .. {hi}");
    assert!(
        lo < PI / 5.0 + 1e-3 && hi > 4.0 * PI / 5.0 - 1e-3,
        "{lo} .. {hi}"
    );
    let mid = cs.iter().filter(|&&c| c < PI / 2.0).count();
    assert!(
        (9500..10500).contains(&mid),
        "uniform: {mid} of 20000 below pi/2"
    );
    assert_ne!(
        zero_one::c_values(7, 10),
        zero_one::c_values(8, 10),
        "the seed counts"
    );
}

#[test]
fn a_constant_observable_has_k_0_at_any_size() {
    // Before the flat bound scaled with the observable, a constant 10 had K_c = -0.10 at
    // c = 0.7: its displacement's round-off passed an absolute bound.
    let cs = zero_one::c_values(1, 9);
    for n in [100, 1000] {
        for level in [0.0, 1e-3, 1.0, -3.0, 10.0, 100.0, 1e6] {
            let phi = vec![level; n];
            for &c in &cs {
                assert_eq!(zero_one::k_c(&phi, c), 0.0, "N = {n}, x = {level}, c = {c}");
            }
        }
    }
}

#[test]
fn a_displacement_is_flat_within_flat_n_cut_times_its_size() {
    // Mutants: the bound looser or tighter (its factors swapped for other operators).
    let lags = 100;
    let spread = |slope: f64| slope * ((lags * lags - 1) as f64 / 12.0).sqrt();
    for size in [1e-3, 10.0, 1e6] {
        for (rel, flat) in [(0.1, true), (10.0, false)] {
            let slope = rel * zero_one::FLAT * lags as f64 * size / spread(1.0);
            let d: Vec<f64> = (1..=lags).map(|s| 0.5 * size + slope * s as f64).collect();
            let k = zero_one::growth(&d, size);
            assert_eq!(
                k == 0.0,
                flat,
                "size {size}, spread {:e} of it: K_c = {k}",
                spread(slope) / size
            );
            if !flat {
                assert!(
                    k > 0.99,
                    "a growing displacement correlates with the lag: {k}"
                );
            }
        }
    }
    // The size is that of the terms the displacement is the difference of.
    let phi = vec![7.0; 200];
    let (d, size) = zero_one::displacement(&phi, 1.1);
    let osc = |s: usize| 49.0 * (1.0 - (s as f64 * 1.1).cos()) / (1.0 - 1.1f64.cos());
    let largest = (1..=20).map(|s| 2.0 * osc(s)).fold(0.0, f64::max);
    assert_eq!(d.len(), 20);
    assert!(
        (size - largest).abs() < 1e-9 * largest,
        "{size} vs {largest}"
    );
}

#[test]
fn an_observation_keeps_every_period_when_the_transient_ends_just_after_a_strobe() {
    // Mutant: the observation one forcing period long instead of periods + 1. The transient
    // ends at 3142 h = 9.426, 0.0012 (under h/2) after the strobe at 3 pi, so the periods-th
    // strobe after it falls within h/2 of the end of an observation of `periods` periods,
    // past the last sample whenever the end rounds down.
    use crate::common::fig3_problem;
    use stickslip::integrate::Method;
    use stickslip::model::Point;
    let pt = Point {
        v_star: 0.5,
        gamma: 0.3,
    };
    let p = fig3_problem(20.0, 3142.0 * 3e-3, Method::Rk4);
    assert_eq!(p.time.k_transient, 3142);
    for periods in 10..=60 {
        let long = zero_one::observation_problem(&p, periods);
        let x = zero_one::observe(&long, &[pt], periods).remove(0);
        assert_eq!(x.map(|x| x.len()), Some(periods), "periods = {periods}");
    }
}

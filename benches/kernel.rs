//! `make bench`: the kernel's speed (trajectory-steps per second on one core) against a
//! straightforward scalar baseline written here, the Fig. 3 run end to end against the
//! same baseline over the whole grid, and a scaling series in grid size and t_end.
//!
//! The baseline is what issue 5 describes: one point at a time, `cos` evaluated at every
//! RK4 stage, three integrations per point (the reference for A, then reference and
//! neighbour again, stopping at divergence), parallel over points with rayon.
//!
//! Set `STICKSLIP_BENCH_SKIP_BASELINE=1` to skip the (about a minute long) full-grid
//! baseline.

use criterion::{BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use stickslip::classify::{classify_batch, Class, Problem, Workspace, LANES};
use stickslip::manifest::Manifest;
use stickslip::model::Point;

fn fig3() -> Manifest {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/fig3.json");
    Manifest::load(&path).expect("experiments/fig3.json loads")
}

fn with(m: &Manifest, n: usize, t_end: f64) -> Manifest {
    let mut m = m.clone();
    m.config.grid.v_star.n = n;
    m.config.grid.gamma.n = n;
    m.config.integration.t_end = t_end;
    m.config.integration.t_transient = t_end / 2.0;
    m.config.record.stride = [n.div_ceil(10), n.div_ceil(10)];
    m.config.record.points.clear();
    m
}

/// The straightforward implementation: returns (chaotic, amplitude, steps taken).
fn baseline_point(p: &Problem, pt: Point) -> (bool, f64, u64) {
    let m = &p.model;
    let tg = &p.time;
    let h = tg.h;
    let f = |x: f64, v: f64, t: f64| {
        let y = v - pt.v_star;
        let sgn = if y > 0.0 {
            1.0
        } else if y < 0.0 {
            -1.0
        } else {
            0.0
        };
        m.a * x - m.b * x * x * x
            + m.epsilon
                * (pt.gamma * libm::cos(m.omega * t)
                    - (m.t0 * sgn - m.alpha * y + m.beta * y * y * y))
    };
    let step = |x: f64, v: f64, t: f64| {
        let k1 = (v, f(x, v, t));
        let k2 = (
            v + h / 2.0 * k1.1,
            f(x + h / 2.0 * k1.0, v + h / 2.0 * k1.1, t + 0.5 * h),
        );
        let k3 = (
            v + h / 2.0 * k2.1,
            f(x + h / 2.0 * k2.0, v + h / 2.0 * k2.1, t + 0.5 * h),
        );
        let k4 = (v + h * k3.1, f(x + h * k3.0, v + h * k3.1, t + h));
        (
            x + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            v + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    };
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for k in 0..=tg.n_steps {
        if k >= tg.k_transient {
            lo = lo.min(x);
            hi = hi.max(x);
        }
        if k < tg.n_steps {
            (x, v) = step(x, v, k as f64 * h);
        }
    }
    let a = (hi - lo) / 2.0;
    let mut steps = tg.n_steps as u64;
    let (mut x, mut v) = (p.x0, p.v0);
    let (mut xn, mut vn) = (p.x0 + p.wandering.delta_rel * a, p.v0);
    for k in 0..=tg.n_steps {
        if k >= tg.k_transient && (x - xn).abs() > p.wandering.alpha * a {
            return (true, a, steps);
        }
        if k < tg.n_steps {
            let t = k as f64 * h;
            (x, v) = step(x, v, t);
            (xn, vn) = step(xn, vn, t);
            steps += 2;
        }
    }
    (false, a, steps)
}

fn kernel_benches(c: &mut Criterion) {
    let m = with(&fig3(), 100, 30.0);
    let problem = m.config.problem();
    let grid = m.config.grid();
    // A row of regular points (no early stop): every lane runs both passes in full.
    let pts: Vec<Point> = (0..LANES)
        .map(|l| grid.point(grid.id(50 + l % 50, 30)))
        .collect();
    let steps = (2 * problem.time.n_steps * LANES) as u64;
    let mut g = c.benchmark_group("one core");
    g.throughput(Throughput::Elements(steps));
    g.sample_size(20);
    let mut ws = Workspace::new(&problem.time);
    g.bench_function(
        BenchmarkId::new("kernel", format!("{LANES} points, t_end 30")),
        |b| b.iter(|| black_box(classify_batch(&problem, black_box(&pts), &mut ws))),
    );
    // The baseline does three integrations for a regular point; throughput is counted in
    // the same two-integration steps so the two rates compare the work of a verdict.
    g.bench_function(
        BenchmarkId::new("baseline", format!("{LANES} points, t_end 30")),
        |b| {
            b.iter(|| {
                for &pt in &pts {
                    black_box(baseline_point(&problem, black_box(pt)));
                }
            })
        },
    );
    g.finish();
}

fn time_run(m: &Manifest) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let opts = stickslip::run::Options {
        results_dir: dir.path().to_path_buf(),
        force: true,
        allow_long: true,
        progress: false,
    };
    let start = Instant::now();
    stickslip::run::run(m, &opts, &|_| {}).expect("run");
    start.elapsed().as_secs_f64()
}

fn end_to_end() {
    let m = fig3();
    let threads = rayon::current_num_threads();
    println!("\n== Fig. 3 end to end ({threads} threads, recording included)");
    let mut times: Vec<f64> = (0..3).map(|_| time_run(&m)).collect();
    times.sort_by(f64::total_cmp);
    println!(
        "stickslip run --force: min {:.2} s, median {:.2} s, max {:.2} s",
        times[0], times[1], times[2]
    );

    if std::env::var_os("STICKSLIP_BENCH_SKIP_BASELINE").is_none() {
        let p = m.config.problem();
        let grid = m.config.grid();
        let ours: Vec<Class> = {
            let mut ws = Workspace::new(&p.time);
            (0..grid.len())
                .collect::<Vec<_>>()
                .chunks(LANES)
                .flat_map(|ids| {
                    let pts: Vec<Point> = ids.iter().map(|&id| grid.point(id)).collect();
                    classify_batch(&p, &pts, &mut ws)
                        .into_iter()
                        .map(|v| v.class)
                })
                .collect()
        };
        let start = Instant::now();
        let base: Vec<(bool, f64, u64)> = (0..grid.len())
            .into_par_iter()
            .map(|id| baseline_point(&p, grid.point(id)))
            .collect();
        let t = start.elapsed().as_secs_f64();
        let steps: u64 = base.iter().map(|b| b.2).sum();
        let agree = base
            .iter()
            .zip(&ours)
            .filter(|(b, o)| b.0 == (**o == Class::Chaotic))
            .count();
        println!(
            "baseline (scalar, cos per stage, 3 integrations, {threads} threads): {t:.2} s, {:.3e} trajectory-steps/s",
            steps as f64 / t
        );
        println!(
            "speed-up of stickslip over the baseline: {:.1}x (median run)",
            t / times[1]
        );
        println!(
            "verdicts equal to the baseline's: {agree} of {}",
            grid.len()
        );
    }

    println!("\n== scaling ({threads} threads; t_transient = t_end / 2; recording included)");
    println!("| grid | t_end | points | wall s | us per point per 1000 steps |");
    println!("|---|---|---|---|---|");
    for (n, t_end) in [
        (25, 300.0),
        (50, 300.0),
        (100, 300.0),
        (50, 75.0),
        (50, 150.0),
    ] {
        let mm = with(&m, n, t_end);
        let t = time_run(&mm);
        let steps = mm.config.time_grid().n_steps as f64;
        println!(
            "| {n}x{n} | {t_end} | {} | {t:.3} | {:.3} |",
            n * n,
            t * 1e6 / (n * n) as f64 / (steps / 1000.0)
        );
    }
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    kernel_benches(&mut c);
    c.final_summary();
    end_to_end();
}

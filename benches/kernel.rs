//! `make bench`: the kernel's speed (trajectory-steps per second on one core) on each SIMD
//! path this CPU has, against a straightforward scalar baseline written here; the Fig. 3
//! run end to end against the same baseline over the whole grid, as a ratio from the same
//! run; what each indicator adds; and a scaling series in grid size and t_end.
//!
//! The baseline is the tests' reference model (`tests/it/common/reference.rs`), the
//! straightforward version issue 5 describes: one point at a time, `cos` evaluated at every
//! RK4 stage, three integrations per point, here run in parallel over points with rayon.
//!
//! Timings on a shared 2-core machine spread by 10-15% from run to run, so every figure is
//! the median of several runs, and the ratios compare medians taken in the same sitting.
//! Set `STICKSLIP_BENCH_SKIP_BASELINE=1` to skip the (about a minute long) full-grid
//! baseline, and `STICKSLIP_BENCH_KERNEL_ONLY=1` to print the kernel table alone.

#[path = "../tests/it/common/reference.rs"]
mod reference;

use rayon::prelude::*;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use stickslip::classify::{classify_batch, Class, Workspace, LANES};
use stickslip::experiment::Kind;
use stickslip::integrate::simd::{self, SimdPath};
use stickslip::kinds::basin::Basin;
use stickslip::manifest::Manifest;
use stickslip::model::Point;

fn experiment(name: &str) -> Manifest {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("experiments/{name}.json"));
    Manifest::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The basin manifest `experiments/{name}.json`.
fn basin_manifest(name: &str) -> stickslip::manifest::basin::BasinConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("experiments/{name}.json"));
    stickslip::experiment::Figure::<stickslip::kinds::basin::Basin>::load(&path)
        .unwrap_or_else(|e| panic!("{name}.json is a basin manifest: {e}"))
        .config
}

fn fig3() -> Manifest {
    experiment("fig3")
}

fn with(m: &Manifest, n: usize, t_end: f64) -> Manifest {
    let mut m = m.clone();
    m.config.grid.v_star.n = n;
    m.config.grid.gamma.n = n;
    m.config.integration.t_end = t_end;
    m.config.integration.t_transient = t_end / 2.0;
    // One recorded point, so the series measures the grid and not the recording (whose
    // cost follows the number of recorded points; see the Fig. 3 line for both together).
    m.config.record.stride = [0, 0];
    m.config.record.points = vec![[1, 1]];
    m.config.record.edge_points = 0;
    m
}

/// The median of `runs` timings of `f`, in seconds.
fn median_seconds(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[runs / 2]
}

/// Counts the floating-point operations (add, sub, mul) of the kernel's own RK4 step, by
/// running [`rk4`] (the one generic step every path compiles) on a number type that counts.
mod count {
    use std::cell::Cell;
    use std::ops::{Add, Mul, Sub};
    use stickslip::integrate::rk4::CoulombOf;
    use stickslip::model::Model;
    use stickslip::real::Real;

    thread_local!(static OPS: Cell<usize> = const { Cell::new(0) });

    #[derive(Clone, Copy)]
    pub struct Counted(pub f64);

    fn tick() {
        OPS.with(|c| c.set(c.get() + 1));
    }

    macro_rules! counted {
        ($tr:ident, $f:ident, $op:tt) => {
            impl $tr for Counted {
                type Output = Counted;
                fn $f(self, o: Counted) -> Counted {
                    tick();
                    Counted(self.0 $op o.0)
                }
            }
        };
    }
    counted!(Add, add, +);
    counted!(Sub, sub, -);
    counted!(Mul, mul, *);

    impl Real for Counted {
        fn splat(v: f64) -> Counted {
            Counted(v)
        }
    }

    /// Paper mode's rule (`T0 sgn(y)`: two compares and two selects, not counted as flops)
    /// or the exact stick's fixed slip mode.
    pub struct Rule(pub Option<f64>);

    impl CoulombOf<Counted> for Rule {
        fn of(&self, m: &Model, y: Counted) -> Counted {
            Counted(self.0.unwrap_or_else(|| m.coulomb(y.0)))
        }
    }

    /// Operations of one RK4 step of one trajectory.
    pub fn rk4_ops(rule: Rule) -> usize {
        OPS.with(|c| c.set(0));
        let m = Model::FIG3;
        let c = Counted;
        std::hint::black_box(stickslip::integrate::rk4::rk4(
            &m,
            &rule,
            c(0.1),
            c(0.5),
            c(1.0),
            c(0.2),
            0.003,
            [1.0, 0.9, 0.8],
        ));
        OPS.with(|c| c.get())
    }
}

/// The machine's peak rate of independent vector multiplies and adds (half of each, as
/// in the RK4 step, and no FMA, which the kernel does not use), per core, measured: on
/// AMD's Zen cores two pipes multiply and two add, so this is 4 vector operations a cycle
/// when the loop keeps enough chains in flight (6 of each on AVX2 against a latency of 3
/// cycles; 12 on AVX-512, whose 32 registers allow it).
mod peak {
    use std::hint::black_box;

    /// `$k` multiply chains and `$k` add chains in registers, `n` rounds, in the intrinsics
    /// of one instruction set (`$v`: its vector type; `$set`, `$mul`, `$add`: its intrinsics).
    macro_rules! chains {
        ($name:ident, $feat:literal, $k:literal, $v:ty, $set:ident, $mul:ident, $add:ident, $red:expr) => {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = $feat)]
            fn $name(n: usize) -> f64 {
                use std::arch::x86_64::*;
                let (f, d) = ($set(black_box(0.999_999_9)), $set(black_box(1e-9)));
                let mut p: [$v; $k] = [$set(1.0); $k];
                let mut s: [$v; $k] = [$set(0.0); $k];
                for _ in 0..n {
                    for i in 0..$k {
                        p[i] = $mul(p[i], f);
                        s[i] = $add(s[i], d);
                    }
                }
                let all = p.iter().chain(&s).fold($set(0.0), |a, &b| $add(a, b));
                $red(all)
            }
        };
    }
    chains!(
        avx512,
        "avx512f",
        12,
        __m512d,
        _mm512_set1_pd,
        _mm512_mul_pd,
        _mm512_add_pd,
        |v| _mm512_reduce_add_pd(v)
    );
    chains!(
        avx2,
        "avx2",
        6,
        __m256d,
        _mm256_set1_pd,
        _mm256_mul_pd,
        _mm256_add_pd,
        |v| _mm_cvtsd_f64(_mm256_castpd256_pd128(v))
    );
    chains!(
        sse2,
        "sse2",
        6,
        __m128d,
        _mm_set1_pd,
        _mm_mul_pd,
        _mm_add_pd,
        |v| _mm_cvtsd_f64(v)
    );

    /// Flop/s of the loop on `path` (one core; the best of 5 runs).
    pub fn flops(path: stickslip::integrate::simd::SimdPath) -> f64 {
        use stickslip::integrate::simd::SimdPath;
        let n = 50_000_000;
        // SAFETY: called only for a path the CPU supports (`SimdPath::supported`); SSE2 is
        // in every x86_64 CPU.
        let (flops_per_round, run): (usize, fn(usize) -> f64) = match path {
            SimdPath::Avx512 => (2 * 12 * 8, |n| unsafe { avx512(n) }),
            SimdPath::Avx2 => (2 * 6 * 4, |n| unsafe { avx2(n) }),
            SimdPath::Baseline => (2 * 6 * 2, |n| unsafe { sse2(n) }),
        };
        let best = (0..5)
            .map(|_| {
                let t = std::time::Instant::now();
                black_box(run(black_box(n)));
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min);
        (n * flops_per_round) as f64 / best
    }
}

/// Trajectory-steps per second on one core: the kernel on each SIMD path the CPU has
/// (forced, as `STICKSLIP_SIMD` does), paper mode and the exact stick, on one batch of
/// regular points (no early stop: every lane runs both passes in full), against the
/// scalar baseline; the RK4 step's operations counted from the kernel; and what share of
/// the path's measured peak those operations reach.
fn kernel() {
    let m = with(&fig3(), 100, 30.0);
    let grid = m.config.grid();
    let pts: Vec<Point> = (0..LANES)
        .map(|l| grid.point(grid.id(50 + l % 50, 30)))
        .collect();
    let paper = m.config.problem();
    let exact = paper
        .clone()
        .with_method(stickslip::integrate::Method::Rk4Event);
    let ops_paper = count::rk4_ops(count::Rule(None));
    let ops_exact = count::rk4_ops(count::Rule(Some(0.3)));
    // The baseline does three integrations for a regular point; its rate is counted in the
    // same two-integration steps, so the two rates compare the work of a verdict.
    let steps = (2 * paper.time.n_steps * LANES) as f64;
    println!("== kernel, one core ({LANES} regular points, t_end 30, median of 15 runs)");
    println!(
        "RK4 step, counted from the kernel: {ops_paper} flops (add, sub, mul) in paper mode, \
         {ops_exact} under a fixed slip mode, plus the Coulomb selects and the per-step checks"
    );
    println!("| path | method | trajectory-steps/s | x baseline | Gflop/s of the step | peak Gflop/s (measured) | share of peak |");
    println!("|---|---|---|---|---|---|---|");
    let base = steps
        / median_seconds(7, || {
            for &pt in &pts {
                black_box(reference::reference_verdict(&paper, black_box(pt)));
            }
        });
    let mut ws = Workspace::new(&paper.time);
    for name in SimdPath::NAMES {
        let path = SimdPath::parse(name).expect("a path name");
        if !path.supported() {
            println!("| {name} | | (not on this CPU) | | | | |");
            continue;
        }
        let peak = peak::flops(path);
        simd::force(path).expect("a supported path");
        for (method, problem, ops) in [("rk4", &paper, ops_paper), ("rk4-event", &exact, ops_exact)]
        {
            let rate = steps
                / median_seconds(15, || {
                    black_box(classify_batch(problem, black_box(&pts), &mut ws));
                });
            let gflops = rate * ops as f64 / 1e9;
            println!(
                "| {name} | {method} | {rate:.3e} | {:.1} | {gflops:.1} | {:.1} | {:.0}% |",
                rate / base,
                peak / 1e9,
                100.0 * gflops * 1e9 / peak
            );
        }
    }
    simd::force(SimdPath::best()).expect("the best path");
    println!("| scalar baseline | rk4 | {base:.3e} | 1.0 | | | |");
}

fn time_run(m: &Manifest) -> f64 {
    let dir = tempfile::tempdir().expect("temp dir");
    let opts = stickslip::run::Options {
        results_dir: dir.path().to_path_buf(),
        force: true,
        allow_long: true,
        allow_large: false,
        progress: false,
        bar: None,
        verify: None,
    };
    let start = Instant::now();
    let fig = stickslip::kinds::map::Map::figure(m);
    stickslip::run::run(&fig, &opts, &|_| {}).expect("run");
    start.elapsed().as_secs_f64()
}

fn end_to_end() {
    let m = fig3();
    let threads = rayon::current_num_threads();
    println!("\n== Fig. 3 end to end ({threads} threads, recording included)");
    let mut times: Vec<f64> = (0..5).map(|_| time_run(&m)).collect();
    times.sort_by(f64::total_cmp);
    println!(
        "stickslip run --force (5 runs): min {:.2} s, median {:.2} s, max {:.2} s",
        times[0], times[2], times[4]
    );
    let event = experiment("fig3-event");
    let mut event_times: Vec<f64> = (0..3).map(|_| time_run(&event)).collect();
    event_times.sort_by(f64::total_cmp);
    println!(
        "fig3-event (rk4-event) run --force: min {:.2} s, median {:.2} s, max {:.2} s; {:.2}x fig3",
        event_times[0],
        event_times[1],
        event_times[2],
        event_times[1] / times[2]
    );

    // A 200 x 200 basin at t_end = 300 (experiments/basin-gamma.json without its uncertainty
    // starts), integration only, against the Fig. 3 run of this sitting.
    let mut basin = basin_manifest("basin-gamma");
    basin.uncertainty = None;
    let tb = median_seconds(3, || {
        black_box(Basin::compute(&basin, "value-1", &|_| {}));
    });
    println!(
        "basin: 200 x 200 starts to t = 300 ({}): {tb:.2} s, {:.2}x the Fig. 3 run (median)",
        basin.dynamics.integration.method,
        tb / times[2]
    );
    let mut paper = basin;
    paper.dynamics.integration.method = stickslip::integrate::Method::Rk4;
    let tp = median_seconds(3, || {
        black_box(Basin::compute(&paper, "value-1", &|_| {}));
    });
    println!(
        "basin, same starts with rk4: {tp:.2} s, {:.2}x the Fig. 3 run (median)",
        tp / times[2]
    );

    // The uncertainty exponent at one value below gamma_c (basins-gamma's gamma = 0.65,
    // its drawn grid left out): what one finding costs, against the Fig. 3 run.
    let mut sweep = basin_manifest("basins-gamma");
    sweep.draw = vec![1];
    let mut fit = None;
    let tu = median_seconds(3, || {
        fit = Basin::compute(&sweep, "value-7", &|_| {}).uncertainty;
    });
    let u = fit.expect("an exponent at gamma = 0.65");
    println!(
        "uncertainty exponent at gamma = {} ({} lines, {} trajectories): {:.3} [{:.3}, {:.3}], half-width {:.3}; {tu:.2} s, {:.2}x the Fig. 3 run (median)",
        u.gamma,
        u.lines,
        u.trajectories,
        u.uncertainty_exponent,
        u.interval_low,
        u.interval_high,
        0.5 * (u.interval_high - u.interval_low),
        tu / times[2]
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
        let base: Vec<reference::Reference> = (0..grid.len())
            .into_par_iter()
            .map(|id| reference::reference_verdict(&p, grid.point(id)))
            .collect();
        let t = start.elapsed().as_secs_f64();
        let steps: u64 = base.iter().map(|b| b.steps).sum();
        let agree = base
            .iter()
            .zip(&ours)
            .filter(|(b, o)| b.chaotic == (**o == Class::Chaotic))
            .count();
        println!(
            "baseline (scalar, cos per stage, 3 integrations, {threads} threads): {t:.2} s, {:.3e} trajectory-steps/s",
            steps as f64 / t
        );
        println!(
            "Fig. 3 run / full-grid baseline: {:.1}x faster (median run, same sitting)",
            t / times[2]
        );
        println!(
            "verdicts equal to the baseline's: {agree} of {}",
            grid.len()
        );
    }

    // What each indicator adds, on a 25 x 25 grid of fig3-indicators (rk4-event).
    let ind = experiment("fig3-indicators");
    let spec = ind
        .config
        .indicators
        .expect("fig3-indicators has indicators");
    let mut base = with(&ind, 25, 300.0);
    base.config.indicators = None;
    let t0 = time_run(&base);
    let mut lyap = base.clone();
    lyap.config.indicators = Some(stickslip::indicators::Indicators {
        lyapunov: spec.lyapunov,
        zero_one: None,
    });
    let mut z01 = base.clone();
    z01.config.indicators = Some(stickslip::indicators::Indicators {
        lyapunov: None,
        zero_one: spec.zero_one,
    });
    let (tl, tz) = (time_run(&lyap), time_run(&z01));
    println!(
        "\n== indicators (25x25 of fig3-indicators, rk4-event, {threads} threads): wandering {t0:.2} s; with Lyapunov {tl:.2} s (+{:.2}x); with the 0-1 test over {} periods {tz:.2} s (+{:.2}x)",
        (tl - t0) / t0,
        spec.zero_one.map(|z| z.periods).unwrap_or(0),
        (tz - t0) / t0
    );

    println!("\n== scaling ({threads} threads; t_transient = t_end / 2; one recorded point)");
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
    kernel();
    if std::env::var_os("STICKSLIP_BENCH_KERNEL_ONLY").is_none() {
        end_to_end();
    }
}

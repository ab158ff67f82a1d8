//! `make bench`: the kernel's speed (trajectory-steps per second on one core) against a
//! straightforward scalar baseline written here, the Fig. 3 run end to end against the
//! same baseline over the whole grid, and a scaling series in grid size and t_end.
//!
//! The baseline is the tests' reference model (`tests/common/reference.rs`), the
//! straightforward version issue 5 describes: one point at a time, `cos` evaluated at every
//! RK4 stage, three integrations per point, here run in parallel over points with rayon.
//!
//! Set `STICKSLIP_BENCH_SKIP_BASELINE=1` to skip the (about a minute long) full-grid
//! baseline.

#[path = "../tests/common/reference.rs"]
mod reference;

use criterion::{BenchmarkId, Criterion, Throughput};
use rayon::prelude::*;
use std::hint::black_box;
use std::path::Path;
use std::time::Instant;
use stickslip::classify::{classify_batch, Class, Workspace, LANES};
use stickslip::manifest::Manifest;
use stickslip::model::Point;

fn experiment(name: &str) -> Manifest {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("experiments/{name}.json"));
    Manifest::load(&path).unwrap_or_else(|e| panic!("{e}"))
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
                    black_box(reference::reference_verdict(&problem, black_box(pt)));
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
        bar: None,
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
    let event = experiment("fig3-event");
    let mut event_times: Vec<f64> = (0..3).map(|_| time_run(&event)).collect();
    event_times.sort_by(f64::total_cmp);
    println!(
        "fig3-event (rk4-event) run --force: min {:.2} s, median {:.2} s, max {:.2} s; {:.2}x fig3",
        event_times[0],
        event_times[1],
        event_times[2],
        event_times[1] / times[1]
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
            "speed-up of stickslip over the baseline: {:.1}x (median run)",
            t / times[1]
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
    let mut c = Criterion::default().configure_from_args();
    kernel_benches(&mut c);
    c.final_summary();
    end_to_end();
}

//! The command line: parse arguments, call the library, turn errors into messages and
//! exit statuses (0 success, 1 failure while running, 2 invalid input).

use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use stickslip::manifest::{Experiment, Manifest};
use stickslip::{explain, inspect, report, run};

#[derive(Parser)]
#[command(
    name = "stickslip",
    version,
    about = "Chaos maps of a stick-slip Duffing oscillator by the wandering-trajectories method",
    long_about = "Chaos maps of a stick-slip Duffing oscillator by the wandering-trajectories method.\n\n\
        Environment: STICKSLIP_SIMD=avx512|avx2|baseline forces the kernels' instruction \
        set (the bytes of every output are the same on each); RAYON_NUM_THREADS sets the \
        default thread count.\n\n\
        `run` integrates every grid point of a manifest and records the results in \
        results/<key>.mcap; `report` turns that file into CSV, SVG and Markdown under \
        reports/<name>/. A manifest with a `kind` of \"friction\" (Fig. 2), \"orbit\" (an orbit \
        diagram along one parameter) or \"portrait\" (phase portraits of a few points) goes \
        the same way (see experiments/fig2.json, orbit-gamma.json, fig3-points.json). Wherever a manifest is accepted, a study (a base manifest with \
        variants, e.g. experiments/fig3-alpha.json) is accepted too: `run` runs every \
        variant, `report` compares them, `key` prints one line per variant. Folders are \
        relative to the current directory.\n\n\
        Exit status: 0 success, 1 failure while running (I/O, lock, no results yet, shards \
        that cannot be merged), 2 invalid input (manifest, arguments, a run too large, a Slurm \
        array that is not a plain range, an unknown STICKSLIP_SIMD)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Integrate every grid point and write results/<key>.mcap (skipped if a verified one
    /// exists); for a study, every variant in turn; for a friction, orbit or portrait
    /// manifest, its curve, sweeps or points.
    Run {
        /// The manifest or study, e.g. experiments/fig3.json, experiments/fig3-alpha.json or
        /// experiments/orbit-gamma.json.
        manifest: PathBuf,
        /// Recompute even if results/<key>.mcap is complete, and drop checkpoints.
        #[arg(long)]
        force: bool,
        /// Run even if the estimated time exceeds one hour.
        #[arg(long)]
        allow_long: bool,
        /// Worker threads (default: SLURM_CPUS_PER_TASK under Slurm, else every core, or
        /// RAYON_NUM_THREADS).
        #[arg(long, value_name = "N")]
        threads: Option<usize>,
        /// Compute only shard K of N (every N-th batch of 32 points, from batch K-1) into
        /// results/<key>.shard-K-of-N.mcap; `stickslip merge` joins them. Under a Slurm job
        /// array it defaults from SLURM_ARRAY_TASK_ID/_MIN/_MAX/_COUNT.
        #[arg(long, value_name = "K/N", value_parser = run::shard::Shard::parse)]
        shard: Option<run::shard::Shard>,
        /// Folder of results.
        #[arg(long, default_value = "results", value_name = "DIR")]
        results: PathBuf,
    },
    /// Join results/<key>.shard-K-of-N.mcap (K = 1..N) into results/<key>.mcap, the same bytes
    /// as a single run. Writes nothing (exit 1) if a shard is missing, damaged, of another key
    /// or split, or has missing or doubled points.
    Merge {
        /// The manifest the shards were run from, e.g. experiments/fig3.json.
        manifest: PathBuf,
        /// Merge again even if results/<key>.mcap exists.
        #[arg(long)]
        force: bool,
        /// Folder of results.
        #[arg(long, default_value = "results", value_name = "DIR")]
        results: PathBuf,
    },
    /// Write reports/<name>/{map.csv, grid.csv, <name>.svg, report.md} from results/<key>.mcap;
    /// for a study, reports/<study>/{summary.csv, <study>.svg, report.md, <variant>/map.csv};
    /// for another kind, reports/<name>/{<name>.svg, friction.csv|orbit.csv|points.csv, report.md}.
    Report {
        /// The manifest or study, e.g. experiments/fig3.json.
        manifest: PathBuf,
        /// Folder of results.
        #[arg(long, default_value = "results", value_name = "DIR")]
        results: PathBuf,
        /// Folder of reports.
        #[arg(long, default_value = "reports", value_name = "DIR")]
        reports: PathBuf,
    },
    /// Print the cache key of a manifest (hex sha256 of its canonical form); for a study, one
    /// line `<key> <label>` per variant.
    Key {
        /// The manifest or study, e.g. experiments/fig3.json.
        manifest: PathBuf,
        /// Print the canonical text that is hashed instead of the key.
        #[arg(long)]
        canonical: bool,
    },
    /// Print the Melnikov threshold at every grid v* of a manifest as CSV:
    /// v_star,gamma_c,gamma_c_quadrature,difference (closed form, docs/numerics.md §5, against
    /// a quadrature of the Melnikov integral along the homoclinic orbit).
    Melnikov {
        /// The manifest, e.g. experiments/fig3.json.
        manifest: PathBuf,
    },
    /// Say whether two manifests (or a manifest and a results file) share a key, and if not,
    /// which resolved fields differ and whether the engine does.
    Explain {
        /// A manifest or a results file (results/<key>.mcap or a shard file).
        a: PathBuf,
        /// A manifest or a results file.
        b: PathBuf,
    },
    /// Recompute a sample of a map's results file or shard file with this binary and compare
    /// every recorded field of each sampled point bit for bit. Exit 0 when all agree, 1
    /// naming each point and field that differs (or a file that cannot be checked), 2 for
    /// bad arguments. Never changes the file.
    Verify {
        /// A results file (results/<key>.mcap), a shard file, or a map manifest (then its
        /// results file under --results).
        file: PathBuf,
        /// Points to recompute; the default, 459, catches a file with 1% of its points
        /// forged with probability at least 99% (1 - 0.99^459 >= 0.99).
        #[arg(long, default_value_t = run::verify::DEFAULT_SAMPLE)]
        sample: usize,
        /// Seed of the sample.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (default: every core, or RAYON_NUM_THREADS).
        #[arg(long)]
        threads: Option<usize>,
        /// Folder of results, for a manifest.
        #[arg(long, default_value = "results")]
        results: PathBuf,
    },
    /// Show what a results file holds, or one point's recorded trajectories.
    Inspect {
        /// An MCAP file written by `stickslip run`.
        file: PathBuf,
        /// A grid node as I,J (1-based), e.g. 10,60.
        #[arg(long, value_name = "I,J", value_parser = parse_node)]
        point: Option<(usize, usize)>,
        /// With --point: write the point's trajectory samples as CSV to stdout.
        #[arg(long, requires = "point")]
        csv: bool,
        /// With --point --csv: write the Poincaré section instead of the trajectory.
        #[arg(long, requires = "csv")]
        poincare: bool,
    },
}

fn parse_node(s: &str) -> Result<(usize, usize), String> {
    let (i, j) = s.split_once(',').ok_or("expected I,J, e.g. 10,60")?;
    let p = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("`{x}` is not a whole number"))
    };
    Ok((p(i)?, p(j)?))
}

fn fail(code: u8, msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

fn load(path: &std::path::Path) -> Result<Manifest, ExitCode> {
    Manifest::load(path).map_err(|e| fail(2, e))
}

fn load_any(path: &std::path::Path) -> Result<Experiment, ExitCode> {
    Experiment::load(path).map_err(|e| fail(2, e))
}

fn run_failed(e: run::RunError) -> ExitCode {
    match e {
        e @ (run::RunError::TooLong { .. } | run::RunError::TooBig { .. }) => fail(2, e),
        e => fail(1, e),
    }
}

fn print_outcome(o: &run::Outcome) {
    match o {
        run::Outcome::Cached { path } => println!("{}", path.display()),
        run::Outcome::Computed {
            path,
            integrated,
            resumed,
            chaotic,
            integrate_seconds,
            seconds,
        } => {
            eprintln!(
                "integrated {integrated} points ({resumed} more from checkpoints) in {seconds:.2} s on {} threads ({integrate_seconds:.2} s grid, {:.2} s recording); {chaotic} chaotic; wrote {}",
                rayon::current_num_threads(),
                seconds - integrate_seconds,
                path.display()
            );
            println!("{}", path.display());
        }
        run::Outcome::Shard {
            path,
            integrated,
            resumed,
            cached,
        } => {
            if !cached {
                eprintln!(
                    "integrated {integrated} points ({resumed} more from checkpoints) on {} threads; wrote {}",
                    rayon::current_num_threads(),
                    path.display()
                );
            }
            println!("{}", path.display());
        }
        run::Outcome::Merged { path, .. } => println!("{}", path.display()),
    }
}

fn print_figure_outcome(o: &run::figure::FigureOutcome) {
    match o {
        run::figure::FigureOutcome::Cached { path } => println!("{}", path.display()),
        run::figure::FigureOutcome::Computed {
            path,
            computed,
            resumed,
            seconds,
        } => {
            eprintln!(
                "computed {computed} parts ({resumed} more from checkpoints) in {seconds:.2} s on {} threads; wrote {}",
                rayon::current_num_threads(),
                path.display()
            );
            println!("{}", path.display());
        }
    }
}

/// `STICKSLIP_SIMD=avx512|avx2|baseline` forces the kernels' instruction set.
fn simd_from_env() -> Result<(), ExitCode> {
    use stickslip::integrate::simd::{self, SimdPath};
    let Ok(name) = std::env::var("STICKSLIP_SIMD") else {
        return Ok(());
    };
    let path = SimdPath::parse(&name).ok_or_else(|| {
        fail(
            2,
            format!(
                "STICKSLIP_SIMD = {name:?} is not a path: use one of {}",
                SimdPath::NAMES.join(", ")
            ),
        )
    })?;
    simd::force(path).map_err(|e| fail(2, format!("STICKSLIP_SIMD = {name:?}: {e}")))
}

/// Run the global thread pool on `threads` workers, when given.
fn set_threads(threads: Option<usize>) -> Result<(), ExitCode> {
    if let Some(n) = threads {
        if n == 0 {
            return Err(fail(2, "--threads must be at least 1"));
        }
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global();
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(code) = simd_from_env() {
        return code;
    }
    match cli.command {
        Command::Run {
            manifest,
            force,
            allow_long,
            threads,
            shard,
            results,
        } => {
            let exp = match load_any(&manifest) {
                Ok(m) => m,
                Err(c) => return c,
            };
            let env = |k: &str| std::env::var(k).ok();
            let shard = match shard {
                Some(s) => Some(s),
                None => match run::shard::Shard::from_slurm(env) {
                    Ok(s) => s,
                    Err(e) => return fail(2, e),
                },
            };
            let threads = match (threads, env("SLURM_CPUS_PER_TASK")) {
                (Some(n), _) => Some(n),
                (None, Some(v)) => match v.trim().parse() {
                    Ok(n) => Some(n),
                    Err(_) => {
                        return fail(
                            2,
                            format!("SLURM_CPUS_PER_TASK = {v:?} is not a whole number"),
                        )
                    }
                },
                (None, None) => None,
            };
            if let Err(c) = set_threads(threads) {
                return c;
            }
            let opts = run::Options {
                results_dir: results,
                force,
                allow_long,
                progress: std::io::stderr().is_terminal(),
                bar: None,
            };
            let log = |line: &str| eprintln!("{line}");
            let outcomes = match (&exp, shard) {
                (Experiment::Manifest(m), Some(sh)) => {
                    run::shard::run_shard(m, &opts, sh, &log).map(|o| vec![o])
                }
                (Experiment::Figure(_), Some(_)) => {
                    return fail(2, "--shard takes a map manifest; a friction, orbit or portrait manifest runs whole")
                }
                (Experiment::Figure(f), None) => {
                    return match run::figure::run_figure(f, &opts, &log) {
                        Ok(o) => {
                            print_figure_outcome(&o);
                            ExitCode::SUCCESS
                        }
                        Err(e) => run_failed(e),
                    }
                }
                (Experiment::Study(_), Some(_)) => {
                    return fail(2, "--shard takes a manifest, not a study: run the study's variants one by one (`stickslip key STUDY` lists them)")
                }
                (Experiment::Manifest(m), None) => run::run(m, &opts, &log).map(|o| vec![o]),
                (Experiment::Study(s), None) => run::study::run_study(s, &opts, &log)
                    .map(|v| v.into_iter().map(|(_, o)| o).collect()),
            };
            match outcomes {
                Ok(outcomes) => {
                    outcomes.iter().for_each(print_outcome);
                    ExitCode::SUCCESS
                }
                Err(e) => run_failed(e),
            }
        }
        Command::Merge {
            manifest,
            force,
            results,
        } => {
            let m = match load(&manifest) {
                Ok(m) => m,
                Err(c) => return c,
            };
            let opts = run::Options {
                results_dir: results,
                force,
                allow_long: true,
                progress: false,
                bar: None,
            };
            match run::shard::merge(&m, &opts, &|line| eprintln!("{line}")) {
                Ok(o) => {
                    print_outcome(&o);
                    ExitCode::SUCCESS
                }
                Err(e) => run_failed(e),
            }
        }
        Command::Report {
            manifest,
            results,
            reports,
        } => {
            let exp = match load_any(&manifest) {
                Ok(m) => m,
                Err(c) => return c,
            };
            let written = match &exp {
                Experiment::Manifest(m) => report::report(m, &results, &reports),
                Experiment::Study(s) => report::study::report(s, &results, &reports),
                Experiment::Figure(f) => report::figure::report(f, &results, &reports),
            };
            match written {
                Ok(files) => {
                    for f in files {
                        println!("{}", f.display());
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => fail(1, e),
            }
        }
        Command::Key {
            manifest,
            canonical,
        } => {
            let exp = match load_any(&manifest) {
                Ok(m) => m,
                Err(c) => return c,
            };
            if let Experiment::Figure(f) = &exp {
                match canonical {
                    true => println!("{}", f.config.canonical()),
                    false => println!("{}", f.key()),
                }
                return ExitCode::SUCCESS;
            }
            for (label, m) in exp.manifests() {
                match (&exp, canonical) {
                    (_, true) => println!("{}", m.config.canonical()),
                    (Experiment::Manifest(_), false) => println!("{}", m.key()),
                    (_, false) => println!("{} {label}", m.key()),
                }
            }
            ExitCode::SUCCESS
        }
        Command::Melnikov { manifest } => {
            let m = match load(&manifest) {
                Ok(m) => m,
                Err(c) => return c,
            };
            let g = m.config.grid();
            let speeds = (1..=g.v_star.n).map(|i| g.v_star.value(i));
            let rows = stickslip::melnikov::table(&m.config.model, speeds);
            use std::io::Write;
            match std::io::stdout().write_all(&report::csv::melnikov(&rows)) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
                Err(e) => fail(1, format!("writing output: {e}")),
            }
        }
        Command::Explain { a, b } => {
            let side = |p: &std::path::Path| {
                explain::load(p).map_err(|e| match e {
                    explain::ExplainError::Manifest(_)
                    | explain::ExplainError::Study { .. }
                    | explain::ExplainError::Kind { .. } => fail(2, e),
                    _ => fail(1, e),
                })
            };
            let (a, b) = match (side(&a), side(&b)) {
                (Ok(a), Ok(b)) => (a, b),
                (Err(c), _) | (_, Err(c)) => return c,
            };
            match explain::explain(&a, &b, &mut std::io::stdout().lock()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => fail(1, e),
            }
        }
        Command::Verify {
            file,
            sample,
            seed,
            threads,
            results,
        } => {
            if sample == 0 {
                return fail(2, "--sample must be at least 1");
            }
            if let Err(c) = set_threads(threads) {
                return c;
            }
            let path = if file.extension().is_some_and(|e| e == "json") {
                match load(&file) {
                    Ok(m) => run::Paths::new(&results, &m.key()).mcap,
                    Err(c) => return c,
                }
            } else {
                file
            };
            match run::verify::verify(&path, sample, seed) {
                Ok(o) if o.differences.is_empty() => {
                    println!(
                        "verified {} of the {} points of {} bit for bit against this binary in {:.2} s (sample seed {seed})",
                        o.checked,
                        o.points,
                        path.display(),
                        o.seconds
                    );
                    ExitCode::SUCCESS
                }
                Ok(o) => {
                    for d in &o.differences {
                        println!(
                            "point ({}, {}) (id {}): `{}` is {} in the file, {} recomputed",
                            d.node.0, d.node.1, d.point, d.field, d.recorded, d.recomputed
                        );
                    }
                    let mut bad: Vec<usize> = o.differences.iter().map(|d| d.point).collect();
                    bad.dedup();
                    fail(
                        1,
                        format!(
                            "{}: {} of the {} points checked differ from this binary's results",
                            path.display(),
                            bad.len(),
                            o.checked
                        ),
                    )
                }
                Err(e) => fail(1, e),
            }
        }
        Command::Inspect {
            file,
            point,
            csv,
            poincare,
        } => {
            let out = std::io::stdout();
            let mut out = out.lock();
            let r = match (point, csv) {
                (Some(node), true) => inspect::point_csv(&file, node, poincare, &mut out),
                (Some(node), false) => inspect::point_summary(&file, node, &mut out),
                (None, _) => inspect::summary(&file, &mut out),
            };
            match r {
                Ok(()) => ExitCode::SUCCESS,
                // `inspect ... | head` closes the pipe early; that is not a failure.
                Err(inspect::InspectError::Out(e))
                    if e.kind() == std::io::ErrorKind::BrokenPipe =>
                {
                    ExitCode::SUCCESS
                }
                Err(
                    e @ (inspect::InspectError::NoSuchPoint { .. }
                    | inspect::InspectError::NotAMap { .. }),
                ) => fail(2, e),
                Err(e) => fail(1, e),
            }
        }
    }
}

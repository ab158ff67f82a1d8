//! The command line: parse arguments, call the library, turn errors into messages and
//! exit statuses (0 success, 1 failure while running, 2 invalid input).

mod cli;

use clap::Parser;
use cli::{Cli, Command, RunArgs};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use stickslip::loaded::Loaded;
use stickslip::manifest::Manifest;
use stickslip::{explain, inspect, report, run};

fn fail(code: u8, msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

fn load(path: &std::path::Path) -> Result<Manifest, ExitCode> {
    Manifest::load(path).map_err(|e| fail(2, e))
}

fn load_any(path: &std::path::Path) -> Result<Loaded, ExitCode> {
    Loaded::load(path).map_err(|e| fail(2, e))
}

/// A run refused for what its manifest asks (exit status 2, naming the manifest), or one
/// that failed (1).
fn run_failed(manifest: &std::path::Path, e: run::RunError) -> ExitCode {
    match e {
        e @ (run::RunError::TooLong { .. }
        | run::RunError::TooBig { .. }
        | run::RunError::TooLarge { .. }) => fail(2, format!("{}: {e}", manifest.display())),
        e => fail(1, e),
    }
}

/// The results files a manifest, study or kind's manifest reads.
fn results_paths(exp: &Loaded, results: &std::path::Path) -> Vec<PathBuf> {
    exp.keys()
        .iter()
        .map(|k| run::Paths::new(results, k).mcap)
        .collect()
}

/// Verify `n` points or parts (seed `seed`) of each file, writing each one's provenance;
/// what agreed goes to stdout (`report` keeps its stdout for the files it writes: stderr),
/// each difference to stdout, and one failure naming every file that differs.
fn verify_paths(paths: &[PathBuf], n: usize, seed: u64, for_report: bool) -> Result<(), ExitCode> {
    let progress = std::io::stderr().is_terminal();
    let mut failures = Vec::new();
    for path in paths {
        let (o, written) =
            run::verify::verify_and_record(path, n, seed, progress).map_err(|e| fail(1, e))?;
        match written {
            Ok(p) if !for_report => eprintln!("wrote {}", p.display()),
            Ok(_) => {}
            Err(e) => eprintln!("could not write the provenance of this verify: {e}"),
        }
        if o.differences.is_empty() {
            match for_report {
                true => eprintln!("{}", o.summary()),
                false => println!("{}", o.summary()),
            }
            continue;
        }
        for line in o.difference_lines() {
            println!("{line}");
        }
        failures.push(o.failure());
    }
    match failures.is_empty() {
        true => Ok(()),
        false if for_report => Err(fail(
            1,
            format!("{}; no report written", failures.join("; ")),
        )),
        false => Err(fail(1, failures.join("; "))),
    }
}

fn print_outcome(o: &run::Outcome) {
    let threads = rayon::current_num_threads();
    match o {
        run::Outcome::Cached { path } | run::Outcome::Merged { path, .. } => {
            println!("{}", path.display())
        }
        run::Outcome::Computed {
            path,
            unit,
            computed,
            resumed,
            seconds,
            map,
        } => {
            let (done, noun) = (unit.done(), unit.noun());
            match map {
                Some(m) => eprintln!(
                    "{done} {computed} {noun} ({resumed} more from checkpoints) in {seconds:.2} s on {threads} threads ({:.2} s grid, {:.2} s recording); {} chaotic; wrote {}",
                    m.compute_seconds,
                    seconds - m.compute_seconds,
                    m.chaotic,
                    path.display()
                ),
                None => eprintln!(
                    "{done} {computed} {noun} ({resumed} more from checkpoints) in {seconds:.2} s on {threads} threads; wrote {}",
                    path.display()
                ),
            }
            println!("{}", path.display());
        }
        run::Outcome::Shard {
            path,
            unit,
            computed,
            resumed,
            cached,
        } => {
            if !cached {
                eprintln!(
                    "{} {computed} {} ({resumed} more from checkpoints) on {threads} threads; wrote {}",
                    unit.done(),
                    unit.noun(),
                    path.display()
                );
            }
            println!("{}", path.display());
        }
    }
}

/// Force the kernels' instruction set, when asked (`--simd`, `STICKSLIP_SIMD`).
fn force_simd(path: Option<stickslip::integrate::simd::SimdPath>) -> Result<(), ExitCode> {
    match path {
        Some(p) => stickslip::integrate::simd::force(p).map_err(|e| {
            fail(
                2,
                format!("--simd (or STICKSLIP_SIMD) = {}: {e}", p.as_str()),
            )
        }),
        None => Ok(()),
    }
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

/// `stickslip run`: a manifest, study or kind, whole or one shard (from the arguments or a
/// Slurm job array), on the threads asked for or Slurm's.
fn run_command(args: RunArgs) -> ExitCode {
    let RunArgs {
        manifest,
        force,
        allow_long,
        allow_large,
        threads,
        shard,
        verify,
        results,
    } = args;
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
    if let Err(c) = set_threads(threads) {
        return c;
    }
    let opts = run::Options {
        results_dir: results,
        force,
        allow_long,
        allow_large,
        progress: std::io::stderr().is_terminal(),
        bar: None,
        verify: verify.map(|n| n as usize),
    };
    let log = |line: &str| eprintln!("{line}");
    let outcomes = match (&exp, shard) {
        (Loaded::Figure(f), sh) => f.run(&opts, sh, &log).map(|o| vec![o]),
        (Loaded::Study(_), Some(_)) => {
            return fail(2, "--shard takes a manifest, not a study: run the study's variants one by one (`stickslip key STUDY` lists them)")
        }
        (Loaded::Study(s), None) => run::study::run_study(s, &opts, &log)
            .map(|v| v.into_iter().map(|(_, o)| o).collect()),
    };
    match outcomes {
        Ok(outcomes) => {
            outcomes.iter().for_each(print_outcome);
            ExitCode::SUCCESS
        }
        Err(e) => run_failed(&manifest, e),
    }
}

/// `merge`: the shards of a manifest into its record (the shards were held to its size).
fn merge_command(
    manifest: PathBuf,
    force: bool,
    verify: Option<u64>,
    results: PathBuf,
) -> ExitCode {
    let exp = match load_any(&manifest) {
        Ok(m) => m,
        Err(c) => return c,
    };
    let opts = run::Options {
        results_dir: results,
        force,
        allow_long: true,
        // The shards were held to the size of this record when they ran.
        allow_large: true,
        progress: false,
        bar: None,
        verify: verify.map(|n| n as usize),
    };
    let log = |line: &str| eprintln!("{line}");
    let merged = match &exp {
        Loaded::Figure(f) => f.merge(&opts, &log),
        Loaded::Study(_) => {
            return fail(
                2,
                "merge takes a manifest, not a study: merge the study's variants one by one (`stickslip key STUDY` lists them)",
            )
        }
    };
    match merged {
        Ok(o) => {
            print_outcome(&o);
            ExitCode::SUCCESS
        }
        Err(e) => run_failed(&manifest, e),
    }
}

/// `report`: the files of a manifest's report, from its verified record (or records).
fn report_command(
    manifest: PathBuf,
    verify: Option<u64>,
    results: PathBuf,
    reports: PathBuf,
) -> ExitCode {
    let exp = match load_any(&manifest) {
        Ok(m) => m,
        Err(c) => return c,
    };
    if let Some(n) = verify {
        let paths = results_paths(&exp, &results);
        if let Err(c) = verify_paths(&paths, n as usize, run::VERIFY_SEED, true) {
            return c;
        }
    }
    let written = match &exp {
        Loaded::Study(s) => report::study::report(s, &results, &reports),
        Loaded::Figure(f) => f.report(&results, &reports),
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

/// `key`: a manifest's key, or its canonical config.
fn key_command(manifest: PathBuf, canonical: bool) -> ExitCode {
    let exp = match load_any(&manifest) {
        Ok(m) => m,
        Err(c) => return c,
    };
    match (&exp, canonical) {
        (Loaded::Figure(f), true) => println!("{}", f.canonical()),
        (Loaded::Figure(f), false) => println!("{}", f.key()),
        (Loaded::Study(s), true) => s
            .variants
            .iter()
            .for_each(|v| println!("{}", v.manifest.config.canonical())),
        (Loaded::Study(s), false) => s
            .variants
            .iter()
            .for_each(|v| println!("{} {}", v.manifest.key(), v.label)),
    }
    ExitCode::SUCCESS
}

/// `melnikov`: the threshold at every grid v* as CSV on stdout.
fn melnikov_command(manifest: PathBuf) -> ExitCode {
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

/// `explain`: which fields make two manifests' or records' keys differ.
fn explain_command(a: PathBuf, b: PathBuf) -> ExitCode {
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

/// `verify`: recompute a sample of a record (or of a manifest's records) bit for bit.
fn verify_command(
    file: PathBuf,
    sample: usize,
    seed: u64,
    threads: Option<usize>,
    results: PathBuf,
) -> ExitCode {
    if sample == 0 {
        return fail(2, "--sample must be at least 1");
    }
    if let Err(c) = set_threads(threads) {
        return c;
    }
    let paths = if file.extension().is_some_and(|e| e == "json") {
        match load_any(&file) {
            Ok(exp) => results_paths(&exp, &results),
            Err(c) => return c,
        }
    } else {
        vec![file]
    };
    match verify_paths(&paths, sample, seed, false) {
        Ok(()) => ExitCode::SUCCESS,
        Err(c) => c,
    }
}

/// `inspect`: a record's summary, or one point's, or its samples as CSV.
fn inspect_command(
    file: PathBuf,
    point: Option<(usize, usize)>,
    csv: bool,
    poincare: bool,
) -> ExitCode {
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
        Err(inspect::InspectError::Out(e)) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            ExitCode::SUCCESS
        }
        Err(
            e @ (inspect::InspectError::NoSuchPoint { .. }
            | inspect::InspectError::NotAMap { .. }
            | inspect::InspectError::Shard { .. }),
        ) => fail(2, e),
        Err(e) => fail(1, e),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(code) = force_simd(cli.simd) {
        return code;
    }
    match cli.command {
        Command::Run(args) => run_command(args),
        Command::Merge {
            manifest,
            force,
            verify,
            results,
        } => merge_command(manifest, force, verify, results),
        Command::Report {
            manifest,
            verify,
            results,
            reports,
        } => report_command(manifest, verify, results, reports),
        Command::Key {
            manifest,
            canonical,
        } => key_command(manifest, canonical),
        Command::Melnikov { manifest } => melnikov_command(manifest),
        Command::Explain { a, b } => explain_command(a, b),
        Command::Verify {
            file,
            sample,
            seed,
            threads,
            results,
        } => verify_command(file, sample, seed, threads, results),
        Command::Inspect {
            file,
            point,
            csv,
            poincare,
        } => inspect_command(file, point, csv, poincare),
    }
}

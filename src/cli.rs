//! The command line's arguments and their help (clap); `main.rs` dispatches them.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use stickslip::run;

/// `--verify` without a value: [`run::verify::DEFAULT_SAMPLE`] points.
const VERIFY_DEFAULT: &str = stickslip::run::verify::DEFAULT_SAMPLE_TEXT;

#[derive(Parser)]
#[command(
    name = "stickslip",
    // What users type, whichever name the binary was built under (the tests build it
    // as `stickslip-cli`, tests/it/Cargo.toml).
    bin_name = "stickslip",
    version = stickslip::VERSION,
    about = "Chaos maps of a stick-slip Duffing oscillator by the wandering-trajectories method",
    long_about = "Chaos maps of a stick-slip Duffing oscillator by the wandering-trajectories method.\n\n\
        Environment: STICKSLIP_SIMD is --simd's default, SLURM_CPUS_PER_TASK --threads' \
        default of `run`; RAYON_NUM_THREADS sets the default thread count otherwise.\n\n\
        `run` integrates every grid point of a manifest and records the results in \
        results/<key>.mcap; `report` turns that file into CSV, SVG and Markdown under \
        reports/<name>/. A manifest with a `kind` of \"friction\" (Fig. 2), \"orbit\" (an orbit \
        diagram along one parameter), \"portrait\" (phase portraits of a few points) or \
        \"basin\" (basins of attraction and their uncertainty exponent) goes the same way \
        (see experiments/fig2.json, orbit-gamma.json, fig3-points.json, basin-gamma.json). Wherever a manifest is accepted, a study (a base manifest with \
        variants, e.g. experiments/fig3-alpha.json) is accepted too: `run` runs every \
        variant, `report` compares them, `key` prints one line per variant. Folders are \
        relative to the current directory.\n\n\
        Exit status: 0 success, 1 failure while running (I/O, lock, no results yet, shards \
        that cannot be merged), 2 invalid input (manifest, arguments, a run too large, a Slurm \
        array that is not a plain range, an unknown STICKSLIP_SIMD)."
)]
pub struct Cli {
    /// Force the kernels' instruction set: avx512, avx2 or baseline (default: the best
    /// this CPU has). The bytes of every output are the same on each.
    #[arg(long, global = true, value_name = "PATH", env = "STICKSLIP_SIMD", value_parser = parse_simd)]
    pub simd: Option<stickslip::integrate::simd::SimdPath>,
    #[command(subcommand)]
    pub command: Command,
}

fn parse_simd(s: &str) -> Result<stickslip::integrate::simd::SimdPath, String> {
    use stickslip::integrate::simd::SimdPath;
    SimdPath::parse(s).ok_or_else(|| {
        format!(
            "{s:?} is not a path: use one of {} (the value of --simd, or of STICKSLIP_SIMD)",
            SimdPath::NAMES.join(", ")
        )
    })
}

#[derive(Subcommand)]
pub enum Command {
    /// Integrate every grid point and write results/<key>.mcap (skipped if a verified one
    /// exists); for a study, every variant in turn; for a friction, orbit, portrait or basin
    /// manifest, its curve, sweeps, points or values.
    Run(RunArgs),
    /// Join results/<key>.shard-K-of-N.mcap (K = 1..N) into results/<key>.mcap, the same bytes
    /// as a single run, for a map or another kind. Writes nothing (exit 1) if a shard is
    /// missing, damaged, of another key or split, or has missing or doubled points (parts).
    Merge {
        /// The manifest the shards were run from, e.g. experiments/fig3.json.
        manifest: PathBuf,
        /// Merge again even if results/<key>.mcap exists.
        #[arg(long)]
        force: bool,
        /// Recompute N of its points (parts of
        /// another kind) of every shard (and of a merged file
        /// before it is reused) with this binary and compare them bit for bit, as
        /// `stickslip verify` does with seed 1 (N: 459 when not given); a shard that differs
        /// stops the merge. Writes <file>.verify.json.
        #[arg(long, value_name = "N", num_args = 0..=1, require_equals = true,
              default_missing_value = VERIFY_DEFAULT, value_parser = clap::value_parser!(u64).range(1..))]
        verify: Option<u64>,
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
        /// Before reading each results file, recompute N of its points (parts of another
        /// kind) with this binary and compare them bit for bit, as `stickslip verify` does
        /// with seed 1 (N: 459 when not given); a file that differs is named (exit 1) and
        /// no report is written. Writes <file>.verify.json.
        #[arg(long, value_name = "N", num_args = 0..=1, require_equals = true,
              default_missing_value = VERIFY_DEFAULT, value_parser = clap::value_parser!(u64).range(1..))]
        verify: Option<u64>,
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
    /// Recompute a sample of a results file or shard file with this binary and compare it
    /// bit for bit: every recorded field of each sampled point of a map (and a recorded
    /// point's trajectories and section), or each sampled part of another kind (the
    /// friction curve, a sweep, a portrait's point, a basin's value). Exit 0 when all agree,
    /// 1 naming each point or part and field that differs (or a file that cannot be
    /// checked), 2 for bad arguments. Never changes the file; writes <file>.verify.json.
    Verify {
        /// A results file (results/<key>.mcap), a shard file, or a map manifest (then its
        /// results file under --results).
        file: PathBuf,
        /// Points (parts of another kind) to recompute; the default, 459, catches a map with
        /// 1% of its points forged with probability at least 99% (1 - 0.99^459 >= 0.99), and
        /// is every part of every kind's manifest in experiments/.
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

/// A thread count of at least 1; the message names both places it may come from, as clap
/// does not say whether it read the option or the environment.
fn parse_threads(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err(format!(
            "{s:?} is not a whole number of threads of at least 1 (the value of --threads, or of SLURM_CPUS_PER_TASK under Slurm)"
        )),
    }
}

/// The arguments of `stickslip run`.
#[derive(Args)]
pub struct RunArgs {
    /// The manifest or study, e.g. experiments/fig3.json, experiments/fig3-alpha.json or
    /// experiments/orbit-gamma.json.
    pub manifest: PathBuf,
    /// Recompute even if results/<key>.mcap is complete, and drop checkpoints.
    #[arg(long)]
    pub force: bool,
    /// Run even if the estimated time exceeds one hour.
    #[arg(long)]
    pub allow_long: bool,
    /// Write the record even if it is estimated above 1 GiB (recorded points x samples
    /// per point; a shard is held to the size of the merged record).
    #[arg(long)]
    pub allow_large: bool,
    /// Worker threads (default: SLURM_CPUS_PER_TASK under Slurm, else every core, or
    /// RAYON_NUM_THREADS).
    #[arg(long, value_name = "N", env = "SLURM_CPUS_PER_TASK", value_parser = parse_threads)]
    pub threads: Option<usize>,
    /// Compute only shard K of N into results/<key>.shard-K-of-N.mcap: of a map, every
    /// N-th batch of 32 points from batch K-1; of another kind, every N-th part from part
    /// K-1 (a basin's or onset map's values). `stickslip merge` joins them. Under a Slurm
    /// job array it defaults from SLURM_ARRAY_TASK_ID/_MIN/_MAX/_COUNT.
    #[arg(long, value_name = "K/N", value_parser = run::shard::Shard::parse)]
    pub shard: Option<run::shard::Shard>,
    /// Before a cached file (or shard) is reused, recompute N of its points (parts of
    /// another kind) with this binary and compare them bit for bit, as `stickslip verify`
    /// does with seed 1 (N: 459 when not given); a file that differs is set aside as
    /// <file>.unverified and recomputed. Writes <file>.verify.json.
    #[arg(long, value_name = "N", num_args = 0..=1, require_equals = true,
          default_missing_value = VERIFY_DEFAULT, value_parser = clap::value_parser!(u64).range(1..))]
    pub verify: Option<u64>,
    /// Folder of results.
    #[arg(long, default_value = "results", value_name = "DIR")]
    pub results: PathBuf,
}

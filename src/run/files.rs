//! The files of a run: written atomically (a temporary file, synced, renamed), one run per
//! key behind an OS lock, and a file that is there reused only when it checks (and with
//! `--verify` recomputes to the same bits), else set aside, never deleted.

use super::{io, verify, Options, Result, RunError};
use crate::record::RecordError;
pub use crate::results::write_atomic;
pub(super) use crate::results::{sync_dir, tmp_name};
use std::fs::File;
use std::path::{Path, PathBuf};

/// `<file>.<why>`, or `<file>.<why>.N` for the first N not taken, so that no earlier file
/// set aside is overwritten.
pub(super) fn aside_name(path: &Path, why: &str) -> PathBuf {
    let base = path.with_extension(format!("mcap.{why}"));
    std::iter::once(base.clone())
        .chain((1..).map(|n| base.with_extension(format!("{why}.{n}"))))
        .find(|p| !p.exists())
        .expect("an unused name exists")
}

/// Take the advisory lock `path` (released by the OS even on `kill -9`).
pub(super) fn lock(path: &Path) -> Result<File> {
    let lock = File::create(path).map_err(io(path))?;
    match lock.try_lock() {
        Ok(()) => Ok(lock),
        Err(std::fs::TryLockError::WouldBlock) => Err(RunError::Locked { path: path.into() }),
        Err(std::fs::TryLockError::Error(e)) => Err(io(path)(e)),
    }
}

/// Why a file that is there cannot be reused.
#[derive(Debug)]
pub(super) enum Unusable {
    /// Its CRCs, key, config or layout are not those of the manifest.
    Damaged(String),
    /// `--verify` recomputed a sample of it and found other bits.
    Unverified(String),
}

impl std::fmt::Display for Unusable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Unusable::Damaged(why) | Unusable::Unverified(why) => f.write_str(why),
        }
    }
}

/// The seed of the sample `--verify` recomputes (that of `stickslip verify`).
pub const VERIFY_SEED: u64 = 1;

/// Whether the file at `path`, which passed or failed its `check`, may be reused: with
/// `--verify`, only after a sample of it was recomputed and agreed (its provenance is
/// written beside it either way).
pub(super) fn reusable<T, E: std::fmt::Display>(
    path: &Path,
    check: std::result::Result<T, E>,
    opts: &Options,
    log: &dyn Fn(&str),
) -> std::result::Result<(), Unusable> {
    check.map_err(|e| Unusable::Damaged(e.to_string()))?;
    let Some(n) = opts.verify else {
        return Ok(());
    };
    let (o, written) = verify::verify_and_record(path, n, VERIFY_SEED, opts.progress)
        .map_err(|e| Unusable::Unverified(e.to_string()))?;
    if let Err(e) = written {
        log(&format!(
            "could not write the provenance of the verify: {e}"
        ));
    }
    if o.differences.is_empty() {
        log(&o.summary());
        return Ok(());
    }
    for line in o.difference_lines().iter().take(verify::LISTED_PER_UNIT) {
        log(line);
    }
    Err(Unusable::Unverified(o.failure()))
}

/// Whether the file at `path` is reused instead of computed again: when it is there, the
/// run is not forced, and its `check` passes (and, with `--verify`, a sample recomputes to
/// the same bits), it logs `used <path> (verified); <then>` and is reused. One that fails
/// is set aside, except that a merge writes over a damaged record (`over_damaged`).
pub(super) fn reuse<T, E: std::fmt::Display>(
    path: &Path,
    check: impl FnOnce() -> std::result::Result<T, E>,
    opts: &Options,
    log: &dyn Fn(&str),
    then: &str,
    over_damaged: bool,
) -> Result<bool> {
    if !path.exists() || opts.force {
        return Ok(false);
    }
    match reusable(path, check(), opts, log) {
        Ok(()) => {
            log(&format!("used {} (verified); {then}", path.display()));
            Ok(true)
        }
        Err(Unusable::Damaged(_)) if over_damaged => Ok(false),
        Err(why) => set_aside(path, &why, log).map(|()| false),
    }
}

/// Move a file that cannot be used aside (never delete what a user computed), as
/// `<file>.damaged` or `<file>.unverified`.
fn set_aside(path: &Path, why: &Unusable, log: &dyn Fn(&str)) -> Result<()> {
    let suffix = match why {
        Unusable::Damaged(_) => "damaged",
        Unusable::Unverified(_) => "unverified",
    };
    let aside = aside_name(path, suffix);
    log(&format!(
        "{} cannot be used ({why}); moved it to {} and recomputing",
        path.display(),
        aside.display()
    ));
    std::fs::rename(path, &aside).map_err(io(path))
}

/// Write `bytes` through `writer` to `path` atomically: a temporary file, synced, renamed.
pub(super) fn write_with(
    path: &Path,
    writer: impl FnOnce(
        std::io::BufWriter<File>,
    ) -> std::result::Result<std::io::BufWriter<File>, RecordError>,
) -> Result<()> {
    let tmp = tmp_name(path);
    let write = || -> std::result::Result<(), RecordError> {
        let file = File::create(&tmp)?;
        let w = writer(std::io::BufWriter::new(file))?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)?;
        sync_dir(path)?;
        Ok(())
    };
    write().map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        RunError::Record {
            path: path.into(),
            source,
        }
    })
}

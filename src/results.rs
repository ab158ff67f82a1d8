//! The results folder as both `run` and `report` see it: where a key's files live, a record
//! read back and checked against the manifest it is meant for, and atomic writes. `run`
//! decides what to compute and when to reuse; `report` only reads; neither needs the other.

use crate::experiment::{Figure, FigureRecord, Kind};
use crate::manifest::Config;
use crate::record::{self, RecordError};
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Paths of a key's files under the results folder.
pub struct Paths {
    pub mcap: PathBuf,
    pub partial: PathBuf,
    pub lock: PathBuf,
}

impl Paths {
    pub fn new(results: &Path, key: &str) -> Paths {
        Paths {
            mcap: results.join(format!("{key}.mcap")),
            partial: results.join(format!("{key}.partial")),
            lock: results.join(format!("{key}.lock")),
        }
    }
}

/// The map record at `path`, verified completely, if it is a record of `config` with `key`.
pub fn check_map(
    path: &Path,
    config: &Config,
    key: &str,
) -> std::result::Result<record::Recorded, RecordError> {
    let bytes = std::fs::read(path)?;
    let rec = record::read(&bytes)?;
    if rec.key != key {
        return Err(RecordError::Mismatch(format!("it records key {}", rec.key)));
    }
    if &rec.config != config {
        return Err(RecordError::Mismatch(
            "its recorded config differs from the manifest".into(),
        ));
    }
    Ok(rec)
}

/// A kind's record at `path`, verified completely, if it is a record of `fig` with `key`.
pub fn check_figure<K: Kind>(
    path: &Path,
    fig: &Figure<K>,
    key: &str,
) -> std::result::Result<FigureRecord<K>, RecordError> {
    let rec = crate::experiment::record::read::<K>(&std::fs::read(path)?)?;
    if rec.key != key {
        return Err(RecordError::Mismatch(format!("it records key {}", rec.key)));
    }
    if rec.config != fig.config {
        return Err(RecordError::Mismatch(
            "its recorded config differs from the manifest".into(),
        ));
    }
    Ok(rec)
}

/// `<file>.tmp`, where a file is written before it is renamed into place.
pub fn tmp_name(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Sync the folder of `path`, so that a rename into it survives a crash.
pub fn sync_dir(path: &Path) -> std::io::Result<()> {
    if let Some(dir) = path.parent() {
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    Ok(())
}

/// Write `bytes` to `path` so that `path` is either absent, unchanged, or complete.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = tmp_name(path);
    let result = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        sync_dir(path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

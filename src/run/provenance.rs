//! `results/<file>.provenance.json`: how a results file came to be, beside it and outside
//! everything that must be byte-identical (wall-clock times and host names live here only).
//!
//! The vocabulary is RO-Crate's Process Run Crate (a schema.org `CreateAction` with
//! `instrument`, `object`, `result`, `startTime`, `endTime`, `actionStatus` and
//! `environment`); what has no term there (engine, key, git state, threads, SIMD path,
//! host, OS, CPU, shard) is given as schema.org `PropertyValue`s under
//! `additionalProperty`.

use crate::integrate::simd;
use serde_json::{json, Value};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

/// What a run knows when it writes its provenance.
pub struct RunInfo<'a> {
    pub key: &'a str,
    pub start: SystemTime,
    /// Files read (the manifest, or the shards of a merge).
    pub inputs: Vec<PathBuf>,
    /// Files written.
    pub outputs: Vec<PathBuf>,
    /// `K/N` for a shard.
    pub shard: Option<String>,
    /// The engine id the results were computed with.
    pub engine: &'a str,
}

/// `<output without .mcap>.provenance.json`.
pub fn path_for(output: &Path) -> PathBuf {
    output.with_extension("provenance.json")
}

/// Hex sha256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn sha256_file(path: &Path) -> Option<String> {
    std::fs::read(path).ok().map(|b| sha256_hex(&b))
}

fn file(path: &Path) -> Value {
    let mut v = json!({ "@id": path.display().to_string(), "@type": "File" });
    if let Some(h) = sha256_file(path) {
        v["sha256"] = json!(h);
    }
    if let Ok(m) = std::fs::metadata(path) {
        v["contentSize"] = json!(m.len().to_string());
    }
    v
}

fn git(args: &[&str]) -> Option<String> {
    let o = std::process::Command::new("git")
        .args(args)
        .stderr(std::process::Stdio::null())
        .output()
        .ok()?;
    o.status
        .success()
        .then(|| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn first_line_with(path: &str, prefix: &str) -> Option<String> {
    std::fs::read_to_string(path).ok()?.lines().find_map(|l| {
        l.strip_prefix(prefix).map(|v| {
            v.trim_start_matches([' ', '\t', ':', '='])
                .trim_matches('"')
                .to_string()
        })
    })
}

fn property(name: &str, value: impl Into<Value>) -> Value {
    json!({ "@type": "PropertyValue", "name": name, "value": value.into() })
}

pub(super) fn utc(t: SystemTime) -> String {
    humantime::format_rfc3339_seconds(t).to_string()
}

/// What is known of the program, the machine and the environment, as `PropertyValue`s.
pub(super) fn machine(engine: &str, key: &str) -> Vec<Value> {
    let mut props = vec![
        property("engine", engine),
        property("key", key),
        property("threads", rayon::current_num_threads() as u64),
        property("simd", simd::current().as_str()),
        property(
            "host",
            std::fs::read_to_string("/proc/sys/kernel/hostname")
                .map(|s| s.trim().to_string())
                .or_else(|_| std::env::var("HOSTNAME"))
                .unwrap_or_else(|_| "unknown".into()),
        ),
        property(
            "os",
            format!(
                "{} {} ({})",
                std::env::consts::OS,
                std::env::consts::ARCH,
                first_line_with("/etc/os-release", "PRETTY_NAME").unwrap_or_default()
            ),
        ),
        property(
            "cpu",
            first_line_with("/proc/cpuinfo", "model name").unwrap_or_else(|| "unknown".into()),
        ),
    ];
    if let Some(commit) = git(&["rev-parse", "HEAD"]) {
        props.push(property("git_commit", commit));
        let dirty =
            git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
        props.push(property("git_dirty", dirty));
    }
    props
}

/// The variables that steer a run.
pub(super) fn environment() -> Vec<Value> {
    std::env::vars()
        .filter(|(k, _)| {
            k.starts_with("STICKSLIP_") || k.starts_with("SLURM_") || k == "RAYON_NUM_THREADS"
        })
        .map(|(k, v)| property(&k, v))
        .collect()
}

pub(super) fn instrument(engine: &str) -> Value {
    json!({
        "@type": "SoftwareApplication",
        "name": "stickslip",
        "version": env!("CARGO_PKG_VERSION"),
        "identifier": engine
    })
}

/// The provenance document of a finished run.
pub fn document(info: &RunInfo) -> Value {
    let args: Vec<String> = std::env::args().collect();
    let mut props = machine(info.engine, info.key);
    if let Some(s) = &info.shard {
        props.push(property("shard", s.as_str()));
    }
    json!({
        "@context": "https://w3id.org/ro/crate/1.1/context",
        "@type": "CreateAction",
        "name": args.join(" "),
        "actionStatus": "http://schema.org/CompletedActionStatus",
        "startTime": utc(info.start),
        "endTime": utc(SystemTime::now()),
        "instrument": instrument(info.engine),
        "object": info.inputs.iter().map(|p| file(p)).collect::<Vec<_>>(),
        "result": info.outputs.iter().map(|p| file(p)).collect::<Vec<_>>(),
        "environment": environment(),
        "additionalProperty": props
    })
}

/// Write the provenance of a finished run beside its first output.
pub fn write(info: &RunInfo) -> std::io::Result<PathBuf> {
    let out = info.outputs.first().expect("a run writes a file");
    let path = path_for(out);
    let mut bytes = serde_json::to_vec_pretty(&document(info)).expect("JSON serialises");
    bytes.push(b'\n');
    super::write_atomic(&path, &bytes)?;
    Ok(path)
}

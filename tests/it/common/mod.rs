//! Helpers shared by the end-to-end tests: small manifests and the binary run in a
//! temporary folder.
#![allow(dead_code)]

pub mod event_reference;
pub mod reference;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The command line under test: `src/main.rs` built in this package (see its Cargo.toml).
pub const BIN: &str = env!("CARGO_BIN_EXE_stickslip-cli");

/// The project's root, where `experiments/`, `Cargo.toml` and `src/` are (this package is
/// `tests/it`).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("tests/it has a grandparent")
        .to_path_buf()
}

/// Fig. 3's model, start and wandering settings at step 3e-3, to `t_end` with the window
/// opening at `t_transient`, under `method`.
pub fn fig3_problem(
    t_end: f64,
    t_transient: f64,
    method: stickslip::integrate::Method,
) -> stickslip::classify::Problem {
    stickslip::classify::Problem::new(
        stickslip::model::Model::FIG3,
        stickslip::integrate::TimeGrid::new(3e-3, t_end, t_transient),
        stickslip::classify::Wandering {
            alpha: 1.0 / 3.0,
            delta_rel: 0.005,
        },
        1.0,
        0.4,
    )
    .with_method(method)
}

/// A small manifest: `nv x ng` grid over the Fig. 3 plane, short times.
pub fn small_manifest(nv: usize, ng: usize, t_end: f64) -> String {
    format!(
        r#"{{
  "name": "small",
  "title": "A small map",
  "model": {{ "a": 1.0, "b": 1.0, "alpha": 0.3, "beta": 0.3, "t0": 0.3, "omega": 2.0, "epsilon": 1.0 }},
  "initial": {{ "x": 1.0, "v": 0.4 }},
  "grid": {{ "v_star": {{ "max": 1.1, "n": {nv} }}, "gamma": {{ "max": 1.5, "n": {ng} }} }},
  "integration": {{ "method": "rk4", "step": 0.003, "t_end": {t_end:?}, "t_transient": {half:?} }},
  "wandering": {{ "alpha": 0.3333333333333333, "delta_rel": 0.005 }},
  "record": {{ "stride": [2, 2], "points": [[1, 1]], "edge_points": 4, "decimate": 20 }}
}}"#,
        half = t_end / 2.0
    )
}

/// `manifest` (a [`small_manifest`]) recording every `n`-th node in each direction instead of
/// every second: the kill-and-resume tests need a grid long enough to be killed in, while
/// what they compare is recorded the same way at any stride.
pub fn sparse(manifest: &str, n: usize) -> String {
    let sparse = manifest.replace(r#""stride": [2, 2]"#, &format!(r#""stride": [{n}, {n}]"#));
    assert_ne!(
        sparse, manifest,
        "a small manifest records at stride [2, 2]"
    );
    sparse
}

pub struct Dir {
    pub tmp: tempfile::TempDir,
}

impl Dir {
    pub fn new() -> Dir {
        Dir {
            tmp: tempfile::tempdir().expect("temp dir"),
        }
    }

    pub fn path(&self) -> &Path {
        self.tmp.path()
    }

    pub fn write(&self, name: &str, text: &str) -> PathBuf {
        let p = self.path().join(name);
        if let Some(parent) = p.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&p, text).unwrap();
        p
    }

    pub fn write_bytes(&self, name: &str, bytes: &[u8]) -> PathBuf {
        let p = self.path().join(name);
        std::fs::write(&p, bytes).unwrap();
        p
    }

    pub fn cmd(&self, args: &[&str]) -> Command {
        let mut c = Command::new(BIN);
        c.args(args).current_dir(self.path());
        c
    }

    pub fn run(&self, args: &[&str]) -> Output {
        self.cmd(args).output().expect("run stickslip")
    }

    pub fn run_env(&self, args: &[&str], key: &str, value: &str) -> Output {
        self.cmd(args)
            .env(key, value)
            .output()
            .expect("run stickslip")
    }

    pub fn read(&self, name: &str) -> Vec<u8> {
        std::fs::read(self.path().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    /// Every file under the folder, relative, sorted.
    pub fn files(&self) -> Vec<String> {
        let mut out = Vec::new();
        walk(self.path(), self.path(), &mut out);
        out.sort();
        out
    }

    pub fn key(&self, manifest: &str) -> String {
        let o = self.run(&["key", manifest]);
        assert!(o.status.success(), "{}", stderr(&o));
        String::from_utf8(o.stdout).unwrap().trim().to_string()
    }
}

fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                out.push(format!("{}/", p.strip_prefix(root).unwrap().display()));
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().display().to_string());
            }
        }
    }
}

/// A named `additionalProperty` of a provenance document.
pub fn provenance_prop<'a>(
    doc: &'a serde_json::Value,
    name: &str,
) -> Option<&'a serde_json::Value> {
    doc["additionalProperty"]
        .as_array()?
        .iter()
        .find(|p| p["name"] == name)
        .map(|p| &p["value"])
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Wait until `partial` holds `blocks` or more checkpoint files, then SIGKILL `child`.
/// Panics if the child finishes first or nothing appears within a minute.
pub fn kill_after_checkpoints(child: &mut std::process::Child, partial: &Path, blocks: usize) {
    let start = std::time::Instant::now();
    loop {
        let n = std::fs::read_dir(partial)
            .map(|r| {
                r.flatten()
                    .filter(|e| e.file_name().to_string_lossy().ends_with(".json"))
                    .count()
            })
            .unwrap_or(0);
        if n >= blocks {
            break;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run finished before it could be killed"
        );
        assert!(start.elapsed() < std::time::Duration::from_secs(60));
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
}

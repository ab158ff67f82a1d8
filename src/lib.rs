//! Chaos maps of a stick-slip Duffing oscillator by the wandering-trajectories method.
//!
//! The pipeline follows the data: a [`manifest`] names the parameters; [`grid`] numbers the
//! points of the (v_star, gamma) plane; [`integrate`] holds the one RK4 step of the
//! [`model`] and its two methods, paper mode (`rk4`) and the exact stick phase
//! (`rk4-event`), behind one lane interface; [`classify`] turns two trajectories into a verdict; [`melnikov`] gives the
//! analytical threshold; [`run`] orchestrates threads, checkpoints and the cache;
//! [`record`] writes and verifies the MCAP file; [`report`] makes CSV, SVG and Markdown
//! from a verified record only; [`inspect`] shows what a record holds; [`explain`] says
//! why two manifests or results files do or do not share a key. Every kind of experiment
//! (the map, the friction law, orbit diagrams, phase portraits, basins) implements one
//! trait, [`experiment::Kind`], in its module under [`kinds`], and goes through the same
//! run, record and report stages.
//!
//! Design choices:
//! - The numerics (`model`, `grid`, `integrate`, `classify`, `melnikov`) are pure functions
//!   over plain numbers: no files, clocks or threads. They are what the cache key
//!   fingerprints (see `build.rs`).
//! - Results are reproducible bit for bit: the forcing is tabulated with `libm`, no fused
//!   multiply-add is used, and SIMD lanes do the scalar formula's operations in order, so
//!   thread count, batch position and CPU do not change a verdict.
//! - Each module boundary has its own error enum (`thiserror`); only `main.rs` turns them
//!   into messages and exit statuses.
//!
//! ```
//! use stickslip::classify::{classify_point, Class, Problem, Wandering};
//! use stickslip::integrate::TimeGrid;
//! use stickslip::model::{Model, Point};
//!
//! let problem = Problem::new(
//!     Model::FIG3,
//!     TimeGrid::new(0.003, 300.0, 150.0),
//!     Wandering { alpha: 1.0 / 3.0, delta_rel: 0.005 },
//!     1.0,
//!     0.4,
//! );
//! // Fig. 3, node (80, 20): a regular cycle.
//! let v = classify_point(&problem, Point { v_star: 0.88, gamma: 0.3 });
//! assert_eq!(v.class, Class::Regular);
//! assert!((v.amplitude - 0.188128).abs() < 1e-6);
//! ```

pub mod attractor;
pub mod basin;
pub mod classify;
pub mod experiment;
pub mod explain;
pub mod grid;
pub mod indicators;
pub mod inspect;
pub mod integrate;
pub mod kinds;
pub mod loaded;
pub mod manifest;
pub mod melnikov;
pub mod model;
pub mod real;
pub mod record;
pub mod replay;
pub mod report;
pub mod results;
pub mod run;

/// The crate's version, which `--version` prints whichever package builds `src/main.rs`
/// (the tests build it in their own package, `tests/it`).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

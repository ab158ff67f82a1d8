//! The integration tests: one crate, so one binary to build and link, with a module per
//! area of the pipeline. `common` holds the helpers and the two independent reference
//! implementations (paper mode and the exact stick phase) that the numerics are checked
//! against.

mod common;

mod attractor;
mod basin;
mod cache;
mod definitions;
mod errors;
mod event;
mod figures;
mod fingerprint;
mod fuzz;
mod golden;
mod indicators;
mod kinds;
mod melnikov;
mod new_kind;
mod numerics;
mod onset;
mod pipeline;
mod shard;
mod step;
mod study;
mod verify;
mod viewer;

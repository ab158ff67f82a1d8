//! The MCAP record of a run: the only module that knows the file format.
//!
//! [`write()`] turns verdicts and traces into a file whose bytes depend on nothing but its
//! inputs (fixed library string, single-threaded zstd, zero create times, messages in a
//! fixed order). [`read()`] verifies a file completely (magic, summary, data-section,
//! summary and chunk CRCs) before anything in it is believed, and gives back what a report
//! needs.

pub mod channels;
pub mod jsonschema;
pub mod read;
pub mod schema;
pub mod select;
pub mod write;

pub use read::{read, verify, Recorded};
pub use write::{write, RunData};

/// What can go wrong writing or reading a record.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("MCAP: {0}")]
    Mcap(#[from] mcap::McapError),
    #[error("I/O: {0}")]
    Io(#[from] std::io::Error),
    #[error("incomplete file: {0}")]
    Incomplete(String),
    #[error(
        "{what} CRC mismatch (stored {stored:08x}, computed {computed:08x}): the file is damaged"
    )]
    Crc {
        what: &'static str,
        stored: u32,
        computed: u32,
    },
    #[error("message on {topic} is not valid: {source}")]
    Json {
        topic: String,
        #[source]
        source: serde_json::Error,
    },
    #[error("the file does not belong to this manifest: {0}")]
    Mismatch(String),
    /// A config that no manifest may have: refused before anything acts on it.
    #[error("the record's config is invalid: {0}")]
    InvalidConfig(String),
    /// A point message whose fields contradict each other (a writer would never make it).
    #[error("point {point}: {what}")]
    Point { point: u64, what: String },
    #[error("the record is of format version {found}; this program reads version {wanted}")]
    Version { found: String, wanted: &'static str },
}

pub type Result<T, E = RecordError> = std::result::Result<T, E>;

//! The kinds of experiment beside the map: the [`Kind`] trait each one implements once, the
//! loaded manifest of a kind ([`Figure`]), and the pieces the kinds compute with.
//!
//! A kind's work comes in named *parts* that are computed independently and checkpointed
//! one by one (`run::figure`): the friction curve is one part; an orbit diagram has three
//! (the sweep from the manifest's initial state, and the sweeps up and down that start
//! each value from the previous one's last section point); a portrait has one per point; a
//! basin one per value. The parts then become the messages of one MCAP record
//! ([`record`]), and the report reads that record back alone. Every part is a pure function
//! of the config: the same bits whatever the thread count or the order in which parts are
//! computed.
//!
//! The pipeline is generic over [`Kind`]: `run` runs any `Figure<K>` on the one run path
//! (cache, lock, checkpoints, shards, provenance), [`record`] writes and reads any kind's
//! record, `report::figure` reports any kind, and `run::verify` recomputes any kind's parts.
//! Which kinds exist, by the name a manifest gives, is the registry in `crate::kinds`, whose
//! modules implement the trait. This module's code and the kinds' are fingerprinted into
//! [`FIGURE_ENGINE`] only, so working on a kind does not re-key a map.

pub mod basin;
pub mod channels;
pub mod friction;
pub mod onset;
pub mod orbit;
pub mod portrait;
pub mod record;

pub use crate::manifest::kinds::{Heading, FIGURE_ENGINE};
use crate::manifest::{self, ManifestError};
use crate::record::Recorded;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::fmt::Debug;
use std::path::{Path, PathBuf};

/// `(topic, schema name, JSON Schema)` of one channel of a record.
pub type Channel = (&'static str, &'static str, serde_json::Value);

/// `(topic, log time in ns, JSON bytes)` of messages to record, in the order they are
/// written.
pub type Messages = Vec<(&'static str, u64, Vec<u8>)>;

/// One message of a verified record, as a kind reads it back.
#[derive(Debug, Clone, Copy)]
pub struct Message<'a> {
    pub topic: &'a str,
    pub log_time: u64,
    pub data: &'a [u8],
}

/// Reports `n` units of progress of a part.
pub type Tick<'a> = &'a (dyn Fn(u64) + Sync);

/// A report's files, by name, as bytes.
pub type Files = Vec<(String, Vec<u8>)>;

/// One kind of experiment, from its manifest to its report. Implemented once per kind on a
/// unit type (`kinds::orbit::Orbit`, ...) and registered in `crate::kinds`.
///
/// The parts' names, their work and their computation are pure functions of the config,
/// so a part computed on any machine, thread or shard is the same bits; `messages` and
/// `data` are inverse to each other over the record, which `run` checks before it renames a
/// merged record into place.
pub trait Kind: Sized + Debug + Clone + PartialEq + Send + Sync + 'static {
    /// The value of `kind` in a manifest.
    const NAME: &'static str;
    /// The resolved, validated settings: what the key hashes (with `kind`).
    type Config: Debug + Clone + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// One computed part; its JSON is the checkpoint's and the shard file's.
    type Part: Debug + Clone + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// What a report gets back from a verified record.
    type Data: Debug + Clone + PartialEq;

    /// Parse and validate a manifest's text; `path` names the file in errors and anchors a
    /// relative `base`.
    fn parse(path: &Path, text: &str) -> manifest::Result<(Heading, Self::Config)>;

    /// Turn a config read back from a record (a JSON object without `kind`) into the text
    /// a manifest of this kind would give, before it is parsed with the manifest's checks.
    fn as_manifest(_config: &mut serde_json::Map<String, serde_json::Value>) {}

    /// The names of the parts, in record order.
    fn parts(config: &Self::Config) -> Vec<String>;

    /// Units of progress of the part named `part` (the `tick`s its compute reports).
    fn work(_config: &Self::Config, _part: &str) -> u64 {
        1
    }

    /// Trajectory-steps of the whole work, for the cost estimate of a run.
    fn trajectory_steps(config: &Self::Config) -> f64;

    /// The memory a run holds and the size of its record, estimated from the config
    /// before anything is computed, so that a manifest asking for more than the machine
    /// or the disk can take is refused with the fields to change. The default (nothing) is
    /// for a kind whose manifest's ranges keep both small, as the friction curve's do.
    fn size(_config: &Self::Config) -> Size {
        Size::default()
    }

    /// Compute the part named `part`; `tick(n)` reports `n` units of progress.
    fn compute(config: &Self::Config, part: &str, tick: Tick) -> Self::Part;

    /// Every channel of the record.
    fn channels(config: &Self::Config) -> Vec<Channel>;

    /// The messages of the record of `parts` (in the order of [`Kind::parts`]).
    fn messages(config: &Self::Config, parts: &[Self::Part]) -> crate::record::Result<Messages>;

    /// The data of a verified record's messages (in file order), checked whole against
    /// `config`.
    fn data(config: &Self::Config, messages: &[Message]) -> crate::record::Result<Self::Data>;

    /// The parts `data` was recorded from, in the order of [`Kind::parts`], so that a part
    /// recomputed by [`Kind::compute`] can be compared with its recorded form.
    fn recorded_parts(config: &Self::Config, data: &Self::Data) -> Vec<Self::Part>;

    /// The report's files; `base` is the verified record of the `base` map manifest when
    /// [`Kind::draws_base`] asks for it and it is there.
    fn report(fig: &Figure<Self>, data: &Self::Data, key: &str, base: Option<&Recorded>) -> Files;

    /// Whether the report draws the base map's record beside its own.
    fn draws_base(_config: &Self::Config) -> bool {
        false
    }
}

/// A config with its kind's name as `kind`, the way it is hashed and recorded.
#[derive(Serialize)]
struct Tagged<'a, C> {
    kind: &'static str,
    #[serde(flatten)]
    config: &'a C,
}

/// The JSON text of `config` with `kind`, as recorded in a record's metadata.
pub fn config_json<K: Kind>(config: &K::Config) -> String {
    serde_json::to_string(&tagged::<K>(config)).expect("a config always serialises")
}

/// `config` with `kind`, indented, as a record's attachment.
pub fn config_pretty<K: Kind>(config: &K::Config) -> Vec<u8> {
    serde_json::to_vec_pretty(&tagged::<K>(config)).expect("a config always serialises")
}

fn tagged<K: Kind>(config: &K::Config) -> Tagged<'_, K::Config> {
    Tagged {
        kind: K::NAME,
        config,
    }
}

/// What a run of a kind holds and writes ([`Kind::size`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Size {
    /// Memory each thread holds while it computes a part (its lanes' observed window and
    /// the forcing table, as a map's run holds them).
    pub per_thread_bytes: f64,
    /// Memory held once for the whole run: the parts, then the record's messages.
    pub held_bytes: f64,
    /// The record's size on disk.
    pub record_bytes: f64,
    /// What makes the record that large, with the fields that set it (for the message of a
    /// refused run).
    pub record_what: String,
    /// The fields to change for less memory or a smaller record.
    pub shrink: &'static str,
}

/// Memory each thread holds while it integrates points of `tg` in SIMD lanes: the observed
/// window of every lane and the forcing table ([`Size::per_thread_bytes`]).
pub fn lanes_bytes(tg: &crate::integrate::TimeGrid) -> f64 {
    let lanes = crate::classify::LANES as f64;
    tg.window_len() as f64 * lanes * 8.0 + tg.n_steps as f64 * 24.0
}

/// A loaded, validated manifest of a kind.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure<K: Kind> {
    pub path: PathBuf,
    /// Names the report folder `reports/<name>/`.
    pub name: String,
    pub title: String,
    pub description: Option<String>,
    pub config: K::Config,
    /// The `base` map manifest's path, when there is one: a report may draw the base map's
    /// record beside its own (an onset map does). Not in the key.
    pub base: Option<PathBuf>,
}

impl<K: Kind> Figure<K> {
    /// Read and validate the manifest at `path`, which must name this kind.
    pub fn load(path: &Path) -> manifest::Result<Figure<K>> {
        let bytes = manifest::study::read(path)?;
        Figure::parse(path, manifest::json_text(path, &bytes)?)
    }

    /// Parse and validate the text of a manifest of this kind; `path` is for messages.
    pub fn parse(path: &Path, text: &str) -> manifest::Result<Figure<K>> {
        let kind = manifest::kinds::kind_of(text);
        if kind.as_deref() != Some(K::NAME) {
            return Err(ManifestError::Invalid {
                path: path.into(),
                field: "kind".into(),
                value: format!("{:?}", kind.unwrap_or_default()),
                allowed: format!("\"{}\"", K::NAME),
            });
        }
        let (h, config) = K::parse(path, text)?;
        if !manifest::valid_name(&h.name) {
            return Err(ManifestError::Invalid {
                path: path.into(),
                field: "name".into(),
                value: format!("{:?}", h.name),
                allowed: "1 to 64 characters from A-Z, a-z, 0-9, '-' and '_' (it names the folder reports/<name>/)".into(),
            });
        }
        Ok(Figure {
            path: path.into(),
            title: h.title.unwrap_or_else(|| h.name.clone()),
            name: h.name,
            description: h.description,
            config,
            base: h
                .base
                .map(|b| path.parent().unwrap_or(Path::new("")).join(b)),
        })
    }

    /// The canonical text hashed into the key: the config with its `kind`, and the engine.
    pub fn canonical(&self) -> String {
        canonical::<K>(&self.config)
    }

    /// The sha256 of [`Figure::canonical`], in hex: the record's file name.
    pub fn key(&self) -> String {
        key::<K>(&self.config)
    }
}

/// The canonical text of `config`: `{"config": <config with kind>, "engine": FIGURE_ENGINE}`
/// with sorted keys.
pub fn canonical<K: Kind>(config: &K::Config) -> String {
    let value = serde_json::json!({
        "config": tagged::<K>(config),
        "engine": FIGURE_ENGINE,
    });
    serde_json::to_string(&value).expect("a config always serialises")
}

/// The key of `config`: the sha256 of its [`canonical`] text, in hex.
pub fn key<K: Kind>(config: &K::Config) -> String {
    let digest = Sha256::digest(canonical::<K>(config).as_bytes());
    digest.iter().map(|b| format!("{b:02x}")).collect()
}

/// A kind's config read back from a record (its JSON text), checked with the manifest's
/// own checks: the text is parsed as a manifest of its kind would be (the config's fields
/// are the manifest's, resolved), so a file from elsewhere passes the same ranges. The error
/// names the field and its range, without a path.
pub fn recorded_config<K: Kind>(text: &str) -> Result<K::Config, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let serde_json::Value::Object(mut o) = v else {
        return Err("the config is not a JSON object".into());
    };
    if o.get("kind").and_then(|k| k.as_str()) != Some(K::NAME) {
        return Err(format!("`kind` is not \"{}\"", K::NAME));
    }
    let mut fields = o.clone();
    fields.remove("kind");
    o.insert("name".into(), "record".into());
    K::as_manifest(&mut o);
    Figure::<K>::parse(Path::new(""), &serde_json::Value::Object(o).to_string())
        .map_err(manifest::without_path)?;
    serde_json::from_value(fields.into()).map_err(|e| e.to_string())
}

/// The `kind` a manifest's or a record config's JSON text names, if it names one as a
/// string (a manifest without one is a map).
pub fn kind_of(text: &str) -> Option<String> {
    manifest::kinds::kind_of(text)
}

/// The checkpoint form of a part: its key and name beside it, as a checkpoint file and as a
/// message of a shard file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Stored<K: Kind> {
    pub key: String,
    pub part: String,
    pub data: K::Part,
}

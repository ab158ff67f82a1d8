//! The kinds of experiment: the [`Kind`] trait each one implements once (the map of Fig. 3
//! included), the loaded manifest of a kind ([`Figure`]), and the pieces the kinds beside
//! the map compute with.
//!
//! A kind's work comes in named *parts* that are computed independently and checkpointed
//! (`run::figure`): a map's parts are its grid points, computed in SIMD batches and
//! checkpointed in blocks ([`Kind::batch`]); the friction curve is one part; an orbit
//! diagram has three (the sweep from the manifest's initial state, and the sweeps up and
//! down that start each value from the previous one's last section point); a portrait has
//! one per point; a basin one per value. The parts then become one MCAP record
//! ([`Kind::write`]; every kind but the map writes its parts as messages through
//! [`record::write_messages`]), and the report reads that record back alone. Every part is
//! a pure function of the config: the same bits whatever the thread count, the batch or
//! the order in which parts are computed.
//!
//! The pipeline is generic over [`Kind`]: `run` runs any `Figure<K>` on the one run path
//! (cache, lock, checkpoints, shards, provenance), [`record`] writes and reads any kind's
//! record, `report::figure` reports any kind, and `run::verify` recomputes any kind's parts.
//! Which kinds exist, by the name a manifest gives, is the registry in `crate::kinds`, whose
//! modules implement the trait. This module's code and the kinds' are fingerprinted into
//! [`FIGURE_ENGINE`] only, so working on a kind does not re-key a map (whose engine is its
//! own, [`Kind::ENGINE`]).

pub mod basin;
pub mod channels;
pub mod difference;
pub mod friction;
pub mod onset;
pub mod orbit;
pub mod portrait;
pub mod record;

pub use crate::manifest::kinds::{Heading, FIGURE_ENGINE};
use crate::manifest::{self, ManifestError};
use crate::record::Recorded;
pub use difference::Difference;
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

/// What a run counts its work in: a map's grid points or a kind's parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    Points,
    Parts,
}

impl Unit {
    /// The plural noun: `points`, `parts`.
    pub fn noun(self) -> &'static str {
        match self {
            Unit::Points => "points",
            Unit::Parts => "parts",
        }
    }

    /// The past tense of the work: `integrated`, `computed`.
    pub fn done(self) -> &'static str {
        match self {
            Unit::Points => "integrated",
            Unit::Parts => "computed",
        }
    }

    /// The work under way: `integrating`, `computing`.
    pub fn doing(self) -> &'static str {
        match self {
            Unit::Points => "integrating",
            Unit::Parts => "computing",
        }
    }

    /// The whole work under way: `integrating the whole grid`, `computing every part`.
    pub fn everything(self) -> &'static str {
        match self {
            Unit::Points => "integrating the whole grid",
            Unit::Parts => "computing every part",
        }
    }
}

/// What a report gets back from a verified record ([`Kind::read`]).
#[derive(Debug, Clone, PartialEq)]
pub struct FigureRecord<K: Kind> {
    pub key: String,
    pub engine: String,
    pub config: K::Config,
    pub data: K::Data,
    /// Messages per topic.
    pub counts: std::collections::BTreeMap<String, u64>,
}

/// One kind of experiment, from its manifest to its report. Implemented once per kind on a
/// unit type (`kinds::map::Map`, `kinds::orbit::Orbit`, ...) and registered in
/// `crate::kinds`.
///
/// The parts' names, their work and their computation are pure functions of the config,
/// so a part computed on any machine, thread or shard is the same bits; `write` and
/// `read` are inverse to each other over the record, which `run` checks before it renames a
/// merged record into place. Most kinds write their record as a list of JSON messages
/// ([`record::write_messages`]); the map streams its own (`crate::record::write`).
pub trait Kind: Sized + Debug + Clone + PartialEq + Send + Sync + 'static {
    /// The value of `kind` in a manifest.
    const NAME: &'static str;
    /// The engine string hashed into the key and written into the record: the fingerprint
    /// of the code that decides this kind's numbers (`build/fingerprint.rs`).
    const ENGINE: &'static str = FIGURE_ENGINE;
    /// What the parts are called in a run's messages.
    const UNIT: Unit = Unit::Parts;
    /// The resolved, validated settings: what the key hashes (with `kind`).
    type Config: Debug + Clone + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// One computed part; its JSON is the checkpoint's and the shard file's.
    type Part: Debug + Clone + PartialEq + Serialize + DeserializeOwned + Send + Sync;
    /// What a report gets back from a verified record.
    type Data: Debug + Clone + PartialEq + Send + Sync;

    /// Parse and validate a manifest's text; `path` names the file in errors and anchors a
    /// relative `base`.
    fn parse(path: &Path, text: &str) -> manifest::Result<(Heading, Self::Config)>;

    /// Turn a config read back from a record (a JSON object without `kind`) into the text
    /// a manifest of this kind would give, before it is parsed with the manifest's checks.
    fn as_manifest(_config: &mut serde_json::Map<String, serde_json::Value>) {}

    /// The canonical text hashed into the key: by default the config with its `kind`, and
    /// [`Kind::ENGINE`], with sorted keys.
    fn canonical(config: &Self::Config) -> String {
        tagged_canonical::<Self>(config)
    }

    /// The names of the parts, in record order.
    fn parts(config: &Self::Config) -> Vec<String>;

    /// How many parts there are: the length of [`Kind::parts`], which a kind with many parts
    /// answers without naming each (a map of up to 10^8 points is refused as too long or too
    /// large from its count alone).
    fn slots(config: &Self::Config) -> usize {
        Self::parts(config).len()
    }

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

    /// The part indices shard `k` of `n` owns, in order: by default every `n`-th part.
    fn owned(config: &Self::Config, (k, n): (usize, usize)) -> Vec<usize> {
        (k - 1..Self::slots(config)).step_by(n).collect()
    }

    /// How many consecutive owned parts a run computes in one call of
    /// [`Kind::compute_batch`] and checkpoints as one file: a map's points go through the
    /// SIMD lanes together, and thousands of one-point files would cost more than the points.
    fn batch(_config: &Self::Config) -> usize {
        1
    }

    /// Compute the part named `part`; `tick(n)` reports `n` units of progress.
    fn compute(config: &Self::Config, part: &str, tick: Tick) -> Self::Part;

    /// Compute the parts `parts` (indices into [`Kind::parts`]), in order: by default one by
    /// one with [`Kind::compute`].
    fn compute_batch(config: &Self::Config, parts: &[usize], tick: Tick) -> Vec<Self::Part> {
        let names = Self::parts(config);
        parts
            .iter()
            .map(|&i| Self::compute(config, &names[i], tick))
            .collect()
    }

    /// Every channel of the record.
    fn channels(config: &Self::Config) -> Vec<Channel>;

    /// Write the record of `parts` (in the order of [`Kind::parts`]) under `key` to `w`; the
    /// bytes depend only on the inputs and the code.
    fn write<W: std::io::Write + std::io::Seek + Send>(
        w: W,
        key: &str,
        config: &Self::Config,
        parts: &[Self::Part],
    ) -> crate::record::Result<W>;

    /// Verify `bytes` completely and read back a record of this kind, checked whole
    /// against its own config.
    fn read(bytes: &[u8]) -> crate::record::Result<FigureRecord<Self>>;

    /// The parts `data` was recorded from, in the order of [`Kind::parts`], so that a part
    /// recomputed by [`Kind::compute`] can be compared with its recorded form.
    fn recorded_parts(config: &Self::Config, data: &Self::Data) -> Vec<Self::Part>;

    /// What a `verify` of the record `bytes` (read back as `data`) checks beyond its
    /// sampled parts `picks` (indices into [`Kind::parts`]): how many more things it
    /// replayed, and where they differ. A map replays the traced points among the sample.
    fn check_more(
        _data: &Self::Data,
        _bytes: &[u8],
        _picks: &[usize],
    ) -> crate::record::Result<(usize, Vec<Difference>)> {
        Ok((0, Vec::new()))
    }

    /// Why a part read from a file (a shard, a checkpoint) is not one that
    /// [`Kind::compute`] can give, if it is not; serde has checked its form already.
    fn check_part(_config: &Self::Config, _part: &Self::Part) -> Result<(), String> {
        Ok(())
    }

    /// How many chaotic points a finished run found, for its closing line.
    fn chaotic(_parts: &[Self::Part]) -> Option<usize> {
        None
    }

    /// The report's files; `companion` is the verified record of the map that
    /// [`Kind::companion`] names, when it is there.
    fn report(
        fig: &Figure<Self>,
        data: &Self::Data,
        key: &str,
        companion: Option<&Recorded>,
    ) -> Files;

    /// The map whose record the report draws beside its own, if any; `base` is the config
    /// of the manifest's `base` map, when it names one that loads. An onset map draws its
    /// base map; a map under `rk4-event` draws the `rk4` map of the same grid.
    fn companion(
        _config: &Self::Config,
        _base: Option<&crate::manifest::Config>,
    ) -> Option<crate::manifest::Config> {
        None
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
        let kind = kind.as_deref().unwrap_or(manifest::kinds::DEFAULT_KIND);
        if kind != K::NAME {
            return Err(ManifestError::Invalid {
                path: path.into(),
                field: "kind".into(),
                value: format!("{kind:?}"),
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

/// The canonical text of `config` under [`Kind::canonical`].
pub fn canonical<K: Kind>(config: &K::Config) -> String {
    K::canonical(config)
}

/// The default [`Kind::canonical`]: `{"config": <config with kind>, "engine": K::ENGINE}`
/// with sorted keys.
fn tagged_canonical<K: Kind>(config: &K::Config) -> String {
    let value = serde_json::json!({
        "config": tagged::<K>(config),
        "engine": K::ENGINE,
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

/// A part with its key and name beside it: one message of a shard file.
#[derive(Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Stored<K: Kind> {
    pub key: String,
    pub part: String,
    pub data: K::Part,
}

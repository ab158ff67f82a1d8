//! Studies: one figure's manifest with some settings varied, each variant resolved into an
//! ordinary manifest.
//!
//! A study names a `base` manifest (relative to the study's folder) and a list of
//! variants, each a label and a set of overrides by dotted path
//! (`{"wandering.alpha": 0.5}`). A variant is the base's JSON with its overrides written
//! in, parsed and validated exactly like a manifest file, so it has its own key: a variant
//! equal to an existing manifest is that manifest's results file. Paths are checked
//! against the fields the base's resolved config has, so a typo gets a did-you-mean; an
//! error in an overridden value names the study file, the variant and the path.
//!
//! A study adds no path through the pipeline: `run` runs its variants one after another
//! and `report` summarises their records.

use super::{field_error, json_text, strip_position, Manifest, ManifestError, Result};
use serde::Deserialize;
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

/// A claim a study tests: it holds when every variant's chaotic set has at least
/// `min_jaccard` Jaccard index with the first variant's.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    pub text: String,
    pub min_jaccard: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawVariant {
    label: String,
    set: Map<String, Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStudy {
    #[serde(rename = "$schema", default)]
    _schema: Option<String>,
    study: String,
    #[serde(default)]
    title: Option<String>,
    #[serde(default)]
    description: Option<String>,
    base: String,
    #[serde(default)]
    claim: Option<Claim>,
    variants: Vec<RawVariant>,
}

/// One variant: its label, the label as a file name, and the resolved manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Variant {
    pub label: String,
    /// The label as a folder name: `reports/<study>/<slug>/`.
    pub slug: String,
    /// The overrides, as written.
    pub set: Vec<(String, Value)>,
    pub manifest: Manifest,
}

/// A loaded study; every variant is a validated manifest.
#[derive(Debug, Clone, PartialEq)]
pub struct Study {
    pub path: PathBuf,
    /// Names the report folder `reports/<name>/`.
    pub name: String,
    pub title: String,
    pub description: Option<String>,
    /// The base manifest's path, as resolved.
    pub base: PathBuf,
    pub claim: Option<Claim>,
    pub variants: Vec<Variant>,
}

/// What a command was given: a manifest or a study.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one per command; boxing would buy nothing
pub enum Experiment {
    Study(Study),
    /// A manifest, read but not yet parsed: `crate::kinds` parses it as the kind it names
    /// (the map when it names none).
    Kind(KindFile),
}

/// The text of a manifest of any kind.
#[derive(Debug, Clone, PartialEq)]
pub struct KindFile {
    pub path: PathBuf,
    /// The `kind` it names, `map` when it names none (not yet checked against the
    /// registry).
    pub kind: String,
    pub text: String,
}

impl Experiment {
    /// Read a manifest or a study (a JSON object with a `study` key).
    pub fn load(path: &Path) -> Result<Experiment> {
        let bytes = read(path)?;
        let text = json_text(path, &bytes)?;
        if is_study(text) {
            return Study::parse(path, text).map(Experiment::Study);
        }
        let kind = super::kinds::kind_of(text);
        Ok(Experiment::Kind(KindFile {
            path: path.into(),
            kind: kind.unwrap_or_else(|| super::kinds::DEFAULT_KIND.into()),
            text: text.to_string(),
        }))
    }
}

/// Whether `text` is a JSON object with a `study` key. Every other value is skipped
/// unparsed, so a manifest's own errors (a number out of range, say) are reported by the
/// manifest loader with their field.
fn is_study(text: &str) -> bool {
    #[derive(Deserialize)]
    struct Peek {
        study: Option<serde::de::IgnoredAny>,
    }
    serde_json::from_str::<Peek>(text).is_ok_and(|p| p.study.is_some())
}

pub(crate) fn read(path: &Path) -> Result<Vec<u8>> {
    if path.is_dir() {
        return Err(ManifestError::IsDirectory { path: path.into() });
    }
    std::fs::read(path).map_err(|source| ManifestError::Io {
        path: path.into(),
        source,
    })
}

pub(super) fn syntax(path: &Path, e: &serde_json::Error) -> ManifestError {
    ManifestError::Syntax {
        path: path.into(),
        line: e.line(),
        column: e.column(),
        message: strip_position(&e.to_string()),
    }
}

fn field(path: &Path, field: impl Into<String>, message: impl Into<String>) -> ManifestError {
    ManifestError::Field {
        path: path.into(),
        field: field.into(),
        message: message.into(),
    }
}

/// `label` as a folder name: ASCII letters, digits, `.`, `-` and `_` kept, anything else
/// `_`.
pub fn slug(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '_') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Every dotted path a variant may set: the leaves and objects of the resolved config.
fn settable(v: &Value, at: &str, out: &mut Vec<String>) {
    if !at.is_empty() {
        out.push(at.to_string());
    }
    if let Value::Object(o) = v {
        for (k, x) in o {
            let p = if at.is_empty() {
                k.clone()
            } else {
                format!("{at}.{k}")
            };
            settable(x, &p, out);
        }
    }
}

/// Write `x` at the dotted `path` in `v`, creating objects on the way.
fn set_path(v: &mut Value, path: &str, x: Value) {
    let mut at = v;
    for seg in path.split('.') {
        if !at.is_object() {
            *at = Value::Object(Map::new());
        }
        at = at
            .as_object_mut()
            .expect("an object")
            .entry(seg)
            .or_insert(Value::Null);
    }
    *at = x;
}

/// The base manifest of a study, as the variants start from it.
struct Base {
    path: PathBuf,
    /// Its JSON with the study's name and no title or description.
    json: Value,
    /// The dotted paths a variant may set.
    known: Vec<String>,
}

impl Study {
    fn parse(path: &Path, text: &str) -> Result<Study> {
        let mut de = serde_json::Deserializer::from_str(text);
        let raw: RawStudy =
            serde_path_to_error::deserialize(&mut de).map_err(|e| field_error(path, e))?;
        check_study(path, &raw)?;
        let base = read_base(path, &raw.base, &raw.study)?;
        let mut variants: Vec<Variant> = Vec::with_capacity(raw.variants.len());
        for (i, rv) in raw.variants.into_iter().enumerate() {
            let v = variant(path, i, rv, &base, &variants)?;
            variants.push(v);
        }
        Ok(Study {
            path: path.into(),
            title: raw.title.unwrap_or_else(|| raw.study.clone()),
            name: raw.study,
            description: raw.description,
            base: base.path,
            claim: raw.claim,
            variants,
        })
    }
}

/// The study's own fields: its name, its claim, and at least one variant.
fn check_study(path: &Path, raw: &RawStudy) -> Result<()> {
    if !super::valid_name(&raw.study) {
        return Err(ManifestError::Invalid {
            path: path.into(),
            field: "study".into(),
            value: format!("{:?}", raw.study),
            allowed: "1 to 64 characters from A-Z, a-z, 0-9, '-' and '_' (it names the folder reports/<study>/)".into(),
        });
    }
    if let Some(c) = &raw.claim {
        if !(0.0..=1.0).contains(&c.min_jaccard) {
            return Err(ManifestError::Invalid {
                path: path.into(),
                field: "claim.min_jaccard".into(),
                value: c.min_jaccard.to_string(),
                allowed: "0 <= min_jaccard <= 1".into(),
            });
        }
    }
    if raw.variants.is_empty() {
        return Err(field(
            path,
            "variants",
            "the list is empty; a study needs at least one variant (the first is the one the others are compared with)",
        ));
    }
    Ok(())
}

/// The study's `base` (relative to its folder), which must be a map manifest.
fn read_base(path: &Path, base: &str, study: &str) -> Result<Base> {
    let dir = path.parent().unwrap_or(Path::new(""));
    let base_path = dir.join(base);
    let base_bytes = std::fs::read(&base_path).map_err(|e| {
        field(
            path,
            "base",
            format!(
                "{base:?}: cannot read {} ({e}); the base is a manifest, named relative to the study's folder",
                base_path.display()
            ),
        )
    })?;
    let base_text = json_text(&base_path, &base_bytes)?;
    if is_study(base_text) {
        return Err(field(
            path,
            "base",
            format!(
                "{base:?} is itself a study; a study's base must be a manifest such as fig3.json"
            ),
        ));
    }
    let manifest = Manifest::parse(&base_path, &base_bytes)?;
    let mut json: Value = serde_json::from_str(base_text).map_err(|e| syntax(&base_path, &e))?;
    let mut known = Vec::new();
    settable(
        &serde_json::to_value(&manifest.config).expect("a config serialises"),
        "",
        &mut known,
    );
    // The variant's descriptive fields come from the study.
    if let Some(o) = json.as_object_mut() {
        o.insert("name".into(), Value::String(study.to_string()));
        o.remove("title");
        o.remove("description");
    }
    Ok(Base {
        path: base_path,
        json,
        known,
    })
}

/// A variant's label: 1 to 64 characters, unique, and unique as a folder name.
fn check_label(path: &Path, i: usize, label: &str, slug: &str, before: &[Variant]) -> Result<()> {
    let at = format!("variants[{i}].label");
    if label.is_empty() || label.len() > 64 {
        return Err(ManifestError::Invalid {
            path: path.into(),
            field: at,
            value: format!("{label:?}"),
            allowed: "1 to 64 characters".into(),
        });
    }
    if let Some((j, _)) = before.iter().enumerate().find(|(_, v)| v.label == label) {
        return Err(field(
            path,
            at,
            format!("{label:?} is the label of variants[{j}] too; labels must be unique"),
        ));
    }
    if let Some((j, other)) = before.iter().enumerate().find(|(_, v)| v.slug == slug) {
        return Err(field(
            path,
            at,
            format!(
                "{label:?} and {:?} (variants[{j}]) both become the folder name `{slug}`; make them differ in letters or digits",
                other.label
            ),
        ));
    }
    Ok(())
}

/// The base's JSON with variant `i`'s `set` applied, and the fields it set, in order.
fn apply_set(
    path: &Path,
    i: usize,
    set: Map<String, Value>,
    base: &Base,
) -> Result<(Value, Vec<(String, Value)>)> {
    let mut json = base.json.clone();
    let mut done: Vec<(String, Value)> = Vec::new();
    for (p, x) in set {
        let name = format!("variants[{i}].set.\"{p}\"");
        if matches!(p.as_str(), "name" | "title" | "description" | "$schema") {
            return Err(field(
                path,
                name,
                "describes the figure, not the computation; a variant is named by its `label`",
            ));
        }
        if !base.known.contains(&p) {
            let hint = base
                .known
                .iter()
                .map(|k| (strsim::levenshtein(&p, k), k))
                .min()
                .filter(|(d, _)| *d <= 3)
                .map(|(_, k)| format!("; did you mean `{k}`?"))
                .unwrap_or_default();
            return Err(field(
                path,
                name,
                format!("unknown field of the manifest{hint} (paths are dotted, e.g. `wandering.alpha`)"),
            ));
        }
        if let Some((q, _)) = done
            .iter()
            .find(|(q, _)| p.starts_with(&format!("{q}.")) || q.starts_with(&format!("{p}.")))
        {
            return Err(field(
                path,
                name,
                format!("overlaps `{q}`, set in the same variant"),
            ));
        }
        set_path(&mut json, &p, x.clone());
        done.push((p, x));
    }
    Ok((json, done))
}

/// Variant `i`: its label checked against the variants `before` it, its set applied to
/// the base, and the result parsed as a manifest, whose errors name the study's field.
fn variant(
    path: &Path,
    i: usize,
    rv: RawVariant,
    base: &Base,
    before: &[Variant],
) -> Result<Variant> {
    let slug = slug(&rv.label);
    check_label(path, i, &rv.label, &slug, before)?;
    let (json, set) = apply_set(path, i, rv.set, base)?;
    let described = PathBuf::from(format!("{} variants[{i}].set", path.display()));
    let bytes = serde_json::to_vec(&json).expect("JSON serialises");
    let mut manifest = Manifest::parse(&described, &bytes).map_err(|e| {
        rename(e, path, |f| {
            set.iter()
                .any(|(p, _)| {
                    f == p || f.starts_with(&format!("{p}.")) || f.starts_with(&format!("{p}["))
                })
                .then(|| format!("variants[{i}].set.\"{f}\""))
        })
    })?;
    manifest.path = path.into();
    manifest.title = rv.label.clone();
    Ok(Variant {
        label: rv.label,
        slug,
        set,
        manifest,
    })
}

/// An error in a variant's manifest, with a field that the variant set renamed to its
/// place in the study file.
fn rename(e: ManifestError, study: &Path, name: impl Fn(&str) -> Option<String>) -> ManifestError {
    match e {
        ManifestError::Field {
            path,
            field,
            message,
        } => match name(&field) {
            Some(f) => ManifestError::Field {
                path: study.into(),
                field: f,
                message,
            },
            None => ManifestError::Field {
                path,
                field,
                message,
            },
        },
        ManifestError::Invalid {
            path,
            field,
            value,
            allowed,
        } => match name(&field) {
            Some(f) => ManifestError::Invalid {
                path: study.into(),
                field: f,
                value,
                allowed,
            },
            None => ManifestError::Invalid {
                path,
                field,
                value,
                allowed,
            },
        },
        other => other,
    }
}

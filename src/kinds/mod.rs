//! The registry of kinds: which [`Kind`] a manifest's `kind` names.
//!
//! Each kind is one module here that implements [`Kind`] on a unit type, and one line of
//! [`registry!`] below; the map ([`map`]) is the first, and the kind of a manifest that
//! names none. Everything else reaches a kind through [`with_kind`]: a caller that must act
//! on "the kind this file names" writes a [`Visit`] whose generic method is monomorphised
//! once per kind, so no stage of the pipeline matches on kinds.
//!
//! The modules are fingerprinted into `FIGURE_ENGINE` (`build/fingerprint.rs`): a kind's
//! channels, messages and parts decide its record's bytes. [`map`] is in the map's
//! `ENGINE` instead, as the map's key is hashed under it.

pub mod basin;
pub mod friction;
pub mod map;
pub mod orbit;
pub mod portrait;

use crate::experiment::{Figure, Kind};
use crate::manifest::{ManifestError, Result};
use std::path::Path;

/// An action on a kind, whichever it is: `visit::<K>()` is called with the kind a name
/// stands for.
pub trait Visit {
    type Out;
    fn visit<K: Kind>(self) -> Self::Out;
}

macro_rules! registry {
    ($($kind:ty),* $(,)?) => {
        /// Every kind a manifest may name, in the order registered (the map first).
        pub const NAMES: &[&str] = &[$(<$kind as Kind>::NAME),*];

        /// `v` applied to the kind named `name`; `None` when no registered kind has that
        /// name.
        pub fn with_kind<V: Visit>(name: &str, v: V) -> Option<V::Out> {
            $(
                if name == <$kind as Kind>::NAME {
                    return Some(v.visit::<$kind>());
                }
            )*
            None
        }
    };
}

registry!(
    map::Map,
    friction::Friction,
    orbit::Orbit,
    portrait::Portrait,
    basin::Basin,
);

/// The error of a manifest or record whose `kind` is not a registered one.
pub fn unknown(path: &Path, kind: &str) -> ManifestError {
    ManifestError::Invalid {
        path: path.into(),
        field: "kind".into(),
        value: format!("{kind:?}"),
        allowed: format!(
            "one of {}",
            NAMES
                .iter()
                .map(|k| format!("\"{k}\""))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The error of a record whose metadata names a `kind` that is not a registered one.
pub fn unknown_in_record(kind: &str) -> crate::record::RecordError {
    crate::record::RecordError::InvalidConfig(format!(
        "`kind` = {kind:?} is not one of {}",
        NAMES.join(", ")
    ))
}

/// Parse `file`'s text as the kind it names and apply `f` to the loaded manifest.
pub fn with_figure<F: OnFigure>(file: &crate::manifest::study::KindFile, f: F) -> Result<F::Out> {
    struct Load<'a, F>(&'a crate::manifest::study::KindFile, F);
    impl<F: OnFigure> Visit for Load<'_, F> {
        type Out = Result<F::Out>;
        fn visit<K: Kind>(self) -> Self::Out {
            let fig = Figure::<K>::parse(&self.0.path, &self.0.text)?;
            Ok(self.1.on(fig))
        }
    }
    with_kind(&file.kind, Load(file, f)).unwrap_or_else(|| Err(unknown(&file.path, &file.kind)))
}

/// An action on a loaded manifest of a kind, whichever it is.
pub trait OnFigure {
    type Out;
    fn on<K: Kind>(self, fig: Figure<K>) -> Self::Out;
}

//! What a command was given, loaded: a study, or one manifest of any kind, the map
//! included, behind one object ([`AnyFigure`]), so that the CLI runs, merges, keys and
//! reports every kind by the same calls and never asks which kind it holds. The one place
//! where a kind's generic `Figure<K>` is erased.

use crate::experiment::{Figure, Kind};
use crate::kinds::{with_figure, OnFigure};
use crate::manifest::{Experiment, Result, Study};
use crate::run::{self, shard::Shard, Options, Outcome};
use std::path::{Path, PathBuf};

/// A loaded manifest of any kind, the map's included.
pub trait AnyFigure {
    /// The value of its `kind`.
    fn kind(&self) -> &'static str;
    fn path(&self) -> &Path;
    fn key(&self) -> String;
    fn canonical(&self) -> String;
    /// Run it whole or one shard of it (see [`run::run`], [`run::shard::run_shard`]).
    fn run(&self, opts: &Options, shard: Option<Shard>, log: &dyn Fn(&str))
        -> run::Result<Outcome>;
    /// Merge its shards ([`run::shard::merge`]).
    fn merge(&self, opts: &Options, log: &dyn Fn(&str)) -> run::Result<Outcome>;
    /// How many slots its run computes, and what they are: a map's grid points, another
    /// kind's parts.
    fn slots(&self) -> (usize, run::Unit);
    /// The channels of its record ([`Kind::channels`]).
    fn channels(&self) -> Vec<crate::experiment::Channel>;
    /// Trajectory-steps of its whole work ([`Kind::trajectory_steps`]).
    fn trajectory_steps(&self) -> f64;
    /// Write its report from its verified record ([`crate::report::figure::report`]).
    fn report(&self, results_dir: &Path, reports_dir: &Path)
        -> crate::report::Result<Vec<PathBuf>>;
}

impl<K: Kind> AnyFigure for Figure<K> {
    fn kind(&self) -> &'static str {
        K::NAME
    }

    fn path(&self) -> &Path {
        &self.path
    }

    fn key(&self) -> String {
        Figure::key(self)
    }

    fn canonical(&self) -> String {
        Figure::canonical(self)
    }

    fn run(
        &self,
        opts: &Options,
        shard: Option<Shard>,
        log: &dyn Fn(&str),
    ) -> run::Result<Outcome> {
        match shard {
            Some(s) => run::shard::run_shard(self, opts, s, log),
            None => run::run(self, opts, log),
        }
    }

    fn merge(&self, opts: &Options, log: &dyn Fn(&str)) -> run::Result<Outcome> {
        run::shard::merge(self, opts, log)
    }

    fn slots(&self) -> (usize, run::Unit) {
        (self.slots(), K::UNIT)
    }

    fn channels(&self) -> Vec<crate::experiment::Channel> {
        K::channels(&self.config)
    }

    fn trajectory_steps(&self) -> f64 {
        K::trajectory_steps(&self.config)
    }

    fn report(
        &self,
        results_dir: &Path,
        reports_dir: &Path,
    ) -> crate::report::Result<Vec<PathBuf>> {
        crate::report::figure::report(self, results_dir, reports_dir)
    }
}

/// A study, or one manifest of any kind.
pub enum Loaded {
    Study(Study),
    Figure(Box<dyn AnyFigure>),
}

impl Loaded {
    /// Read the manifest or study at `path`, and parse a kind's manifest as the kind it
    /// names (an error names `kind` when no registered kind has that name).
    pub fn load(path: &Path) -> Result<Loaded> {
        struct Boxed;
        impl OnFigure for Boxed {
            type Out = Box<dyn AnyFigure>;
            fn on<K: Kind>(self, fig: Figure<K>) -> Box<dyn AnyFigure> {
                Box::new(fig)
            }
        }
        Ok(match Experiment::load(path)? {
            Experiment::Study(s) => Loaded::Study(s),
            Experiment::Kind(file) => Loaded::Figure(with_figure(&file, Boxed)?),
        })
    }

    /// The key of every record this stands for: one for a manifest, one per variant of a
    /// study.
    pub fn keys(&self) -> Vec<String> {
        match self {
            Loaded::Study(s) => s.variants.iter().map(|v| v.manifest.key()).collect(),
            Loaded::Figure(f) => vec![f.key()],
        }
    }
}

/// Verify `bytes` completely and read them back as a record, or a shard file
/// (`shard`), of the kind their metadata names; what they hold is dropped. For checks of
/// untrusted files that do not need the data.
pub fn read_any(bytes: &[u8], shard: bool) -> crate::record::Result<()> {
    struct Read<'a>(&'a [u8], bool);
    impl crate::kinds::Visit for Read<'_> {
        type Out = crate::record::Result<()>;
        fn visit<K: Kind>(self) -> Self::Out {
            match self.1 {
                true => crate::run::figure_shard::read_shard::<K>(self.0).map(|_| ()),
                false => crate::experiment::record::read::<K>(self.0).map(|_| ()),
            }
        }
    }
    crate::record::verify(bytes)?;
    let kind = crate::experiment::record::kind(bytes)?;
    crate::kinds::with_kind(&kind, Read(bytes, shard))
        .unwrap_or_else(|| Err(crate::kinds::unknown_in_record(&kind)))
}

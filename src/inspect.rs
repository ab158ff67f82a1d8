//! `stickslip inspect`: what a results file holds, for people without a viewer.

use crate::record::{self, RecordError};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum InspectError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Record {
        path: PathBuf,
        #[source]
        source: RecordError,
    },
    #[error("point ({i}, {j}) is not on the {nv} x {ng} grid (1 <= i <= {nv}, 1 <= j <= {ng})")]
    NoSuchPoint {
        i: usize,
        j: usize,
        nv: usize,
        ng: usize,
    },
    #[error("point ({i}, {j}) has no recorded trajectory; recorded points are listed by `stickslip inspect FILE` (field `recorded` of /stickslip/point)")]
    NotRecorded { i: usize, j: usize },
    #[error("{}: this is a `{kind}` record, which has no grid points; --point takes a map record (`stickslip inspect FILE` shows what it holds)", path.display())]
    NotAMap { path: PathBuf, kind: String },
    #[error("{}: this is a shard file, which holds verdicts but no trajectories; --point takes a whole map record (`stickslip merge MANIFEST` joins the shards into one)", path.display())]
    Shard { path: PathBuf },
    #[error("writing output: {0}")]
    Out(#[from] std::io::Error),
}

pub type Result<T, E = InspectError> = std::result::Result<T, E>;

fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| InspectError::Io {
        path: path.into(),
        source,
    })
}

/// The `kind` a verified record names in its metadata; `None` for a map, which names none.
fn kind(path: &Path, bytes: &[u8]) -> Result<Option<String>> {
    let rerr = |source| InspectError::Record {
        path: path.into(),
        source,
    };
    record::verify(bytes).map_err(rerr)?;
    Ok(record::read::metadata(bytes).map_err(rerr)?.remove("kind"))
}

fn open(path: &Path) -> Result<(Vec<u8>, record::Recorded)> {
    let bytes = read_bytes(path)?;
    let meta = record::read::metadata(&bytes).ok();
    if meta.is_some_and(|m| crate::run::figure_shard::is_figure_shard(&m)) {
        return Err(InspectError::Shard { path: path.into() });
    }
    if let Some(kind) = kind(path, &bytes)? {
        return Err(InspectError::NotAMap {
            path: path.into(),
            kind,
        });
    }
    let rec = record::read(&bytes).map_err(|source| InspectError::Record {
        path: path.into(),
        source,
    })?;
    Ok((bytes, rec))
}

/// The file, key, engine and every topic with its message count and schema.
fn header(
    path: &Path,
    bytes: &[u8],
    (key, engine): (&str, &str),
    counts: &std::collections::BTreeMap<String, u64>,
    out: &mut dyn Write,
) -> Result<()> {
    let summary = mcap::Summary::read(bytes)
        .map_err(|e| InspectError::Record {
            path: path.into(),
            source: e.into(),
        })?
        .expect("verified files have a summary");
    writeln!(out, "file:    {} ({} bytes)", path.display(), bytes.len())?;
    writeln!(out, "key:     {key}")?;
    writeln!(out, "engine:  {engine}")?;
    let mut channels: Vec<_> = summary.channels.values().collect();
    channels.sort_by_key(|c| c.id);
    writeln!(out, "topics:")?;
    for c in channels {
        let schema = c.schema.as_ref().map(|s| s.name.as_str()).unwrap_or("-");
        let n = counts.get(&c.topic).copied().unwrap_or(0);
        writeln!(
            out,
            "  {:<24} {:>9} messages  schema {schema} ({})",
            c.topic, n, c.message_encoding
        )?;
    }
    Ok(())
}

/// The summary of a kind's record, or of a shard file of any kind (`shard`): its header, its
/// kind, a shard's split and how many of the parts it holds, and its config.
fn kind_summary(
    path: &Path,
    bytes: &[u8],
    kind: &str,
    shard: bool,
    out: &mut dyn Write,
) -> Result<()> {
    struct Summary<'a> {
        path: &'a Path,
        bytes: &'a [u8],
        shard: bool,
        out: &'a mut dyn Write,
    }
    impl Summary<'_> {
        fn shard<K: crate::experiment::Kind>(self) -> Result<()> {
            let rerr = |source| InspectError::Record {
                path: self.path.into(),
                source,
            };
            let s = crate::run::figure_shard::read_shard::<K>(self.bytes).map_err(rerr)?;
            let topic = crate::run::figure_shard::TOPIC_PART.to_string();
            let counts = [(topic, s.parts.len() as u64)].into();
            let out = self.out;
            header(self.path, self.bytes, (&s.key, &s.engine), &counts, out)?;
            writeln!(out, "kind:    {}", K::NAME)?;
            let (held, of) = (s.parts.len(), K::slots(&s.config));
            let unit = K::UNIT.noun();
            writeln!(out, "shard:   {}/{}, {held} of the {of} {unit}", s.k, s.n)?;
            config::<K>(&s.config, out)
        }
    }
    fn config<K: crate::experiment::Kind>(c: &K::Config, out: &mut dyn Write) -> Result<()> {
        let config = crate::experiment::config_pretty::<K>(c);
        writeln!(out, "config:\n{}", String::from_utf8_lossy(&config))?;
        Ok(())
    }
    impl crate::kinds::Visit for Summary<'_> {
        type Out = Result<()>;
        fn visit<K: crate::experiment::Kind>(self) -> Result<()> {
            if self.shard {
                return self.shard::<K>();
            }
            let rec = crate::experiment::record::read::<K>(self.bytes).map_err(|source| {
                InspectError::Record {
                    path: self.path.into(),
                    source,
                }
            })?;
            let out = self.out;
            header(
                self.path,
                self.bytes,
                (&rec.key, &rec.engine),
                &rec.counts,
                out,
            )?;
            writeln!(out, "kind:    {}", K::NAME)?;
            config::<K>(&rec.config, out)
        }
    }
    let s = Summary {
        path,
        bytes,
        shard,
        out,
    };
    crate::kinds::with_kind(kind, s).unwrap_or_else(|| {
        Err(InspectError::Record {
            path: path.into(),
            source: crate::kinds::unknown_in_record(kind),
        })
    })
}

/// Topics, counts, schemas, key, engine and config; for a map also the points; for a shard
/// file its split and how many parts it holds.
pub fn summary(path: &Path, out: &mut dyn Write) -> Result<()> {
    let bytes = read_bytes(path)?;
    let meta = record::read::metadata(&bytes).ok();
    if let Some(m) = meta.filter(crate::run::figure_shard::is_figure_shard) {
        return kind_summary(path, &bytes, &m["kind"], true, out);
    }
    if let Some(kind) = kind(path, &bytes)? {
        return kind_summary(path, &bytes, &kind, false, out);
    }
    let (bytes, rec) = open(path)?;
    header(path, &bytes, (&rec.key, &rec.engine), &rec.counts, out)?;
    let chaotic = rec.points.iter().filter(|p| p.chaotic).count();
    let recorded: Vec<String> = rec
        .points
        .iter()
        .filter(|p| p.recorded)
        .map(|p| format!("{},{}", p.i, p.j))
        .collect();
    writeln!(out, "points:  {} ({chaotic} chaotic)", rec.points.len())?;
    writeln!(
        out,
        "recorded points ({}): {}",
        recorded.len(),
        recorded.join(" ")
    )?;
    writeln!(
        out,
        "config:\n{}",
        serde_json::to_string_pretty(&rec.config).expect("config serialises")
    )?;
    Ok(())
}

fn point_id(rec: &record::Recorded, (i, j): (usize, usize)) -> Result<usize> {
    let g = rec.config.grid();
    if i == 0 || j == 0 || i > g.v_star.n || j > g.gamma.n {
        return Err(InspectError::NoSuchPoint {
            i,
            j,
            nv: g.v_star.n,
            ng: g.gamma.n,
        });
    }
    Ok(g.id(i, j))
}

/// The verdict of one point and how much of it was recorded.
pub fn point_summary(path: &Path, node: (usize, usize), out: &mut dyn Write) -> Result<()> {
    let (bytes, rec) = open(path)?;
    let id = point_id(&rec, node)?;
    let p = &rec.points[id];
    writeln!(
        out,
        "{}",
        serde_json::to_string_pretty(p).expect("point serialises")
    )?;
    if p.recorded {
        let trace = record::read::point_trace(&bytes, id as u64).map_err(|source| {
            InspectError::Record {
                path: path.into(),
                source,
            }
        })?;
        writeln!(
            out,
            "recorded: {} trajectory samples, {} Poincaré points (use --csv)",
            trace.samples.len(),
            trace.strobes.len()
        )?;
    } else {
        writeln!(out, "recorded: no trajectory for this point")?;
    }
    Ok(())
}

/// One point's trajectory samples (or Poincaré section) as CSV.
pub fn point_csv(
    path: &Path,
    node: (usize, usize),
    poincare: bool,
    out: &mut dyn Write,
) -> Result<()> {
    let (bytes, rec) = open(path)?;
    let id = point_id(&rec, node)?;
    if !rec.points[id].recorded {
        return Err(InspectError::NotRecorded {
            i: node.0,
            j: node.1,
        });
    }
    let trace =
        record::read::point_trace(&bytes, id as u64).map_err(|source| InspectError::Record {
            path: path.into(),
            source,
        })?;
    let (traj, strobes) = (trace.samples, trace.strobes);
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(out);
    let err = |e: csv::Error| InspectError::Out(std::io::Error::other(e));
    if poincare {
        w.write_record(["m", "t", "x", "v", "x_neighbour", "v_neighbour"])
            .map_err(err)?;
        for s in &strobes {
            w.write_record([
                s.m.to_string(),
                s.t.to_string(),
                s.x.to_string(),
                s.v.to_string(),
                s.x_neighbour.to_string(),
                s.v_neighbour.to_string(),
            ])
            .map_err(err)?;
        }
    } else {
        w.write_record([
            "k",
            "t",
            "x",
            "v",
            "x_neighbour",
            "v_neighbour",
            "separation",
            "threshold",
            "observed",
        ])
        .map_err(err)?;
        for s in &traj {
            w.write_record([
                s.k.to_string(),
                s.t.to_string(),
                s.x.to_string(),
                s.v.to_string(),
                s.x_neighbour.to_string(),
                s.v_neighbour.to_string(),
                s.separation.to_string(),
                s.threshold.to_string(),
                u8::from(s.observed).to_string(),
            ])
            .map_err(err)?;
        }
    }
    w.flush()?;
    Ok(())
}

//! Topics and message types (their JSON Schemas are in [`super::jsonschema`]).
//!
//! Every channel is JSON with a `jsonschema` schema that keeps to what Lichtblick's strict
//! parser accepts: each object has `"type": "object"` and `"properties"`, each property
//! has exactly one type, there is no `null`, no union and no array of arrays. Where a
//! value may be absent (a regular point has no divergence time) a flag says so and the
//! number is 0. All numbers are finite and all integers are below 2^53.

use base64::Engine as _;
use serde::{Deserialize, Serialize};

pub const TOPIC_POINT: &str = "/stickslip/point";
pub const TOPIC_TRAJECTORY: &str = "/stickslip/trajectory";
pub const TOPIC_POINCARE: &str = "/stickslip/poincare";
pub const TOPIC_MAP: &str = "/stickslip/map";
pub const TOPIC_MELNIKOV: &str = "/stickslip/melnikov";
pub const TOPIC_SECTION: &str = "/stickslip/section";
pub const TOPIC_SAMPLES: &str = "/stickslip/samples";
/// The x axes of the XY plots of the samples, section and Melnikov topics, each on a topic
/// of its own, message for message beside its topic (see [`SamplesXMsg`]).
pub const TOPIC_SAMPLES_X: &str = "/stickslip/samples_x";
pub const TOPIC_SECTION_X: &str = "/stickslip/section_x";
pub const TOPIC_MELNIKOV_X: &str = "/stickslip/melnikov_x";

/// Name of the metadata record that carries the key, engine and config.
pub const METADATA_NAME: &str = "stickslip";
/// Name of the attachment that carries the resolved config.
pub const ATTACHMENT_NAME: &str = "manifest.json";
/// Version of the layout of topics and messages in a file.
pub const FORMAT_VERSION: &str = "5";

/// Which chaos a point shows: "stick-slip" or "slip-slip" for a chaotic point (whether its
/// reference sticks in the observed window), "none" otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChaosType {
    StickSlip,
    SlipSlip,
    None,
}

impl ChaosType {
    /// The type of a point of class `class` whose reference does or does not stick.
    pub fn of(class: crate::classify::Class, sticks: bool) -> ChaosType {
        match (class, sticks) {
            (crate::classify::Class::Chaotic, true) => ChaosType::StickSlip,
            (crate::classify::Class::Chaotic, false) => ChaosType::SlipSlip,
            _ => ChaosType::None,
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            ChaosType::StickSlip => "stick-slip",
            ChaosType::SlipSlip => "slip-slip",
            ChaosType::None => "none",
        }
    }
}

/// The verdict of one grid point (`/stickslip/point`, one message per point, log time 0).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointMsg {
    /// Id of the point: `(j - 1) n_v + (i - 1)`.
    pub point: u64,
    pub i: u64,
    pub j: u64,
    pub v_star: f64,
    pub gamma: f64,
    /// "regular", "chaotic", "unbounded" or "zeno".
    pub class: crate::classify::Class,
    /// 0 regular, 1 chaotic, 2 unbounded.
    pub class_id: u64,
    pub chaotic: bool,
    /// Whether the neighbour diverged; `t_star` is meaningful only then.
    pub diverged: bool,
    pub t_star: f64,
    pub amplitude: f64,
    pub max_separation: f64,
    /// `alpha * amplitude`.
    pub threshold: f64,
    /// Melnikov threshold gamma_c(v_star).
    pub gamma_melnikov: f64,
    pub above_melnikov: bool,
    /// Whether the point has trajectories on `/stickslip/trajectory`.
    pub recorded: bool,
    /// Share of the observed window the reference spends sticking (`rk4`: a proxy, the
    /// share of steps over which `y = v - v_star` changes sign or is zero).
    pub stick_fraction: f64,
    /// Sticks of the reference that begin in the observed window (`rk4`: runs of such
    /// steps).
    pub stick_episodes: u64,
    /// The period of the reference's attractor in forcing periods, from its Poincaré
    /// section over the second half of the window; 0 for an aperiodic one (or one longer
    /// than `period.p_max`).
    pub period: u64,
    pub chaos_type: ChaosType,
    /// Indicators, present when the manifest asks for them (and the trajectory stayed
    /// bounded): the largest Lyapunov exponent (variational) and whether it is above the
    /// manifest's threshold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov_chaotic: Option<bool>,
    /// `rk4` only: Benettin's two-trajectory exponent at the two `d0`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov_d0_small: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov_d0_large: Option<f64>,
    /// The 0-1 test's K and whether it is above the manifest's threshold.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k01: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k01_chaotic: Option<bool>,
}

/// One recorded sample of a point's two trajectories (`/stickslip/trajectory`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryMsg {
    pub point: u64,
    pub i: u64,
    pub j: u64,
    /// Sample index: `t = k h`.
    pub k: u64,
    pub t: f64,
    pub x: f64,
    pub v: f64,
    pub x_neighbour: f64,
    pub v_neighbour: f64,
    /// `|x - x_neighbour|`.
    pub separation: f64,
    /// `alpha * amplitude`; the point is chaotic once `separation` exceeds it after the
    /// transient.
    pub threshold: f64,
    /// Whether `t` lies in the observed window (after the transient).
    pub observed: bool,
}

/// One stroboscopic sample, `t = 2 pi m / omega` after the transient (`/stickslip/poincare`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoincareMsg {
    pub point: u64,
    pub i: u64,
    pub j: u64,
    pub m: u64,
    pub t: f64,
    pub x: f64,
    pub v: f64,
    pub x_neighbour: f64,
    pub v_neighbour: f64,
}

/// The whole Poincaré section of one recorded point as arrays (`/stickslip/section`, one
/// message per recorded point, log time 0): the samples of `/stickslip/poincare`, in order.
/// A plot of one array against another draws one mark per element, so viewers that join
/// successive messages by lines (Foxglove 1.x) still draw the section as a scatter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionMsg {
    pub point: u64,
    pub i: u64,
    pub j: u64,
    pub m: Vec<u64>,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub x_neighbour: Vec<f64>,
    pub v_neighbour: Vec<f64>,
}

/// The Melnikov threshold curve, sampled in v_star (`/stickslip/melnikov`, one message).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MelnikovMsg {
    pub v_star: Vec<f64>,
    pub gamma_c: Vec<f64>,
    /// The cusp `a / sqrt(2 b)`.
    pub cusp_v_star: f64,
    pub gamma_c_at_cusp: f64,
}

/// Every recorded point's sample at one time (`/stickslip/samples`, one message per sample
/// time, at that log time): what the layouts plot. A viewer preloads a plotted topic whole
/// before it picks the point (`points[:]{point==$point}`), and the 2001 messages of this
/// topic load far sooner than the 300150 of `/stickslip/trajectory` (one per point and
/// sample), which took a viewer a minute or more. A point whose trajectory left the bounds
/// is absent from the times after it left.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplesMsg {
    /// Sample index: `t = k h`.
    pub k: u64,
    pub t: f64,
    /// Whether `t` lies in the observed window (after the transient).
    pub observed: bool,
    pub points: Vec<SamplePoint>,
}

/// One point of a [`SamplesMsg`]: the fields of its `/stickslip/trajectory` message that
/// the plots read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplePoint {
    pub point: u64,
    pub separation: f64,
    pub threshold: f64,
    pub x: f64,
    pub v: f64,
    pub v_neighbour: f64,
}

/// The x values of one [`SamplesMsg`] (`/stickslip/samples_x`, same log time), for the
/// phase portraits. An XY plot needs its x path on another topic than its y paths:
/// Lichtblick 1.28 feeds a preloaded topic to the x axis or to the series, never to both,
/// and then draws nothing; Foxglove 1.48 pairs the n-th x message with the n-th y message,
/// so the two topics carry the same times and points in the same order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplesXMsg {
    pub k: u64,
    pub observed: bool,
    pub points: Vec<SamplePointX>,
}

/// One point of a [`SamplesXMsg`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SamplePointX {
    pub point: u64,
    pub x: f64,
    pub x_neighbour: f64,
}

/// The x values of one `/stickslip/section` message (`/stickslip/section_x`; see
/// [`SamplesXMsg`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionXMsg {
    pub point: u64,
    pub x: Vec<f64>,
    pub x_neighbour: Vec<f64>,
}

/// The x values of `/stickslip/melnikov` (`/stickslip/melnikov_x`; see [`SamplesXMsg`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MelnikovXMsg {
    pub v_star: Vec<f64>,
}

/// The map message (`/stickslip/map`): the grid, and beside its cells the verdicts of the
/// recorded points. A panel that shows one verdict reads it here rather than among the
/// 10000 messages of `/stickslip/point`: a viewer re-sends only the last message of a
/// topic to a panel that subscribes late, and the one message of this topic is the one
/// needed. The message panel subscribes as soon as the layout loads, so the map is in the
/// first frame and the viewer has it for the 3D panel however late that one subscribes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapMsg {
    #[serde(flatten)]
    pub grid: GridMsg,
    pub recorded: Vec<PointMsg>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Time {
    pub sec: u64,
    pub nsec: u64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Vector2 {
    pub x: f64,
    pub y: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PackedElementField {
    pub name: String,
    pub offset: u64,
    /// foxglove.NumericType; 7 is FLOAT32.
    #[serde(rename = "type")]
    pub kind: u64,
}

/// `foxglove.Grid`: the map as an image of cells in the (v_star, gamma) plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridMsg {
    pub timestamp: Time,
    pub frame_id: String,
    pub pose: Pose,
    pub column_count: u64,
    pub cell_size: Vector2,
    pub row_stride: u64,
    pub cell_stride: u64,
    pub fields: Vec<PackedElementField>,
    /// Little-endian cells, base64.
    pub data: String,
}

/// foxglove.NumericType FLOAT32.
pub const FLOAT32: u64 = 7;

impl GridMsg {
    /// A grid of float32 cells, `fields` in this order in each cell, laid out in rows of
    /// `columns` cells of size `cell` from the corner `origin`, in frame `frame_id`, with
    /// an unrotated pose and a timestamp of `sec` seconds.
    pub fn float32(
        frame_id: &str,
        sec: u64,
        origin: [f64; 2],
        cell: [f64; 2],
        columns: usize,
        fields: &[&str],
        cells: &[f32],
    ) -> GridMsg {
        let bytes: Vec<u8> = cells.iter().flat_map(|c| c.to_le_bytes()).collect();
        let stride = 4 * fields.len() as u64;
        GridMsg {
            timestamp: Time { sec, nsec: 0 },
            frame_id: frame_id.into(),
            pose: Pose {
                position: Vector3 {
                    x: origin[0],
                    y: origin[1],
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
            column_count: columns as u64,
            cell_size: Vector2 {
                x: cell[0],
                y: cell[1],
            },
            row_stride: stride * columns as u64,
            cell_stride: stride,
            fields: fields
                .iter()
                .enumerate()
                .map(|(k, name)| PackedElementField {
                    name: (*name).into(),
                    offset: 4 * k as u64,
                    kind: FLOAT32,
                })
                .collect(),
            data: base64::engine::general_purpose::STANDARD.encode(bytes),
        }
    }
}

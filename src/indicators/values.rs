//! What the indicators give one point: a plain type below both the classifier (whose
//! verdict carries it) and the indicators that fill it in, so neither imports the other.

use serde::{Deserialize, Serialize};

/// One point's indicator values (each `None` when not asked for, or when a trajectory
/// left every bound).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Values {
    /// Largest exponent, variational (with saltation under `rk4-event`), per unit time.
    pub lyapunov: Option<f64>,
    /// Two-trajectory estimates at the two `d0` (`rk4` only).
    pub lyapunov_d0: Option<[f64; 2]>,
    /// The 0-1 test's K.
    pub k01: Option<f64>,
}

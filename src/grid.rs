//! The parameter plane and the order of its points (docs/numerics.md §2).
//!
//! The grid is left-open: `v_star_i = v_max i / n_v` for `i = 1..=n_v` and likewise for
//! `gamma_j`. Points are numbered row by row, `id = (j - 1) n_v + (i - 1)`, so that the id
//! is also the cell index of a row-major image whose rows are gamma and columns v_star
//! (the layout of `foxglove.Grid`), and neighbouring ids share gamma and have close belt
//! speeds, which keeps the points of one SIMD batch alike.

use crate::model::Point;
use serde::{Deserialize, Serialize};

/// One axis of the plane: `n` nodes in `(0, max]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    pub max: f64,
    pub n: usize,
}

impl Axis {
    /// Value of the 1-based node `i`.
    pub fn value(&self, i: usize) -> f64 {
        self.max * i as f64 / self.n as f64
    }
}

/// The `(v_star, gamma)` plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    pub v_star: Axis,
    pub gamma: Axis,
}

impl Grid {
    pub fn len(&self) -> usize {
        self.v_star.n * self.gamma.n
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Id of the 1-based node `(i, j)`.
    pub fn id(&self, i: usize, j: usize) -> usize {
        (j - 1) * self.v_star.n + (i - 1)
    }

    /// The 1-based `(i, j)` of an id.
    pub fn ij(&self, id: usize) -> (usize, usize) {
        (id % self.v_star.n + 1, id / self.v_star.n + 1)
    }

    pub fn point(&self, id: usize) -> Point {
        let (i, j) = self.ij(id);
        Point {
            v_star: self.v_star.value(i),
            gamma: self.gamma.value(j),
        }
    }
}

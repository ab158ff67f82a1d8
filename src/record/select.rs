//! Which grid points get full trajectories in the file.
//!
//! The union, in id order, of a sub-grid (every `stride`-th node along each axis), the
//! nodes listed in the manifest, and up to `edge_points` points on the edge of the chaotic
//! domain (chaotic points with a regular 4-neighbour), spread evenly over that edge.

use crate::classify::Class;
use crate::grid::Grid;
use crate::manifest::Record;

pub fn recorded_points(grid: &Grid, record: &Record, classes: &[Class]) -> Vec<usize> {
    let mut ids = Vec::new();
    let [sv, sg] = record.stride;
    if sv > 0 && sg > 0 {
        for j in (sg..=grid.gamma.n).step_by(sg) {
            for i in (sv..=grid.v_star.n).step_by(sv) {
                ids.push(grid.id(i, j));
            }
        }
    }
    ids.extend(record.points.iter().map(|&[i, j]| grid.id(i, j)));
    let edge: Vec<usize> = (0..grid.len())
        .filter(|&id| classes[id] == Class::Chaotic && borders_regular(grid, classes, id))
        .collect();
    let want = record.edge_points.min(edge.len());
    ids.extend((0..want).map(|m| edge[m * edge.len() / want]));
    ids.sort_unstable();
    ids.dedup();
    ids
}

fn borders_regular(grid: &Grid, classes: &[Class], id: usize) -> bool {
    let (i, j) = grid.ij(id);
    let (nv, ng) = (grid.v_star.n, grid.gamma.n);
    let mut near = Vec::with_capacity(4);
    if i > 1 {
        near.push(grid.id(i - 1, j));
    }
    if i < nv {
        near.push(grid.id(i + 1, j));
    }
    if j > 1 {
        near.push(grid.id(i, j - 1));
    }
    if j < ng {
        near.push(grid.id(i, j + 1));
    }
    near.into_iter().any(|n| classes[n] == Class::Regular)
}

//! How mixed the basins are at the scale of a few cells of the grid of starts (pure): the
//! basin entropy S_b and the boundary basin entropy S_bb (Daza, Wagemakers, Georgeot,
//! Guéry-Odelin and Sanjuán, Sci. Rep. 6, 31416, 2016), and the ball test of Puy, Daza,
//! Wagemakers and Sanjuán (Commun. Nonlinear Sci. Numer. Simul. 95, 105588, 2021).
//!
//! The grid is `nx` by `nv` labels, start `(i, j)` at `j nx + i`. A box's entropy is
//! `-sum p ln p` over the shares of the labels in it; [`UNSETTLED`] cells are left out of
//! every box and ball, like the uncertainty exponent leaves out pairs with an unsettled
//! member. S_b averages over every box, S_bb over the boxes with two labels or more; with
//! two attractors S_bb <= ln 2, so S_bb > ln 2 is a sufficient sign of a fractal boundary
//! (not a necessary one). The ball test averages the entropy of random discs on the
//! boundary and compares it with a smooth boundary's value in the plane, 0.4395, which
//! a disc cut by a straight line gives: within one standard error below it, or one
//! standard error plus the disc's discretisation bias `0.224 r^-1.006` above it, reads
//! as smooth.

use super::UNSETTLED;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// The mean entropy of a disc cut by a smooth boundary in the plane.
pub const SMOOTH_BALL_ENTROPY: f64 = 0.4395093;

fn entropy_of(labels: &mut Vec<u32>) -> f64 {
    labels.retain(|&l| l != UNSETTLED);
    if labels.is_empty() {
        return 0.0;
    }
    labels.sort_unstable();
    let n = labels.len() as f64;
    let mut h = 0.0;
    let mut i = 0;
    while i < labels.len() {
        let j = i + labels[i..].iter().take_while(|&&l| l == labels[i]).count();
        let p = (j - i) as f64 / n;
        h -= p * libm::log(p);
        i = j;
    }
    h
}

/// S_b and S_bb over boxes of `side` by `side` cells (a remainder of the grid that does
/// not fill a box is left out).
#[derive(Debug, Clone, PartialEq)]
pub struct Entropy {
    pub side: usize,
    pub boxes: u64,
    pub boundary_boxes: u64,
    pub s_b: f64,
    /// 0 when no box holds two labels.
    pub s_bb: f64,
}

pub fn basin_entropy(grid: &[u32], nx: usize, nv: usize, side: usize) -> Entropy {
    assert!(grid.len() == nx * nv && side >= 1);
    let (bx, bv) = (nx / side, nv / side);
    let (mut sum, mut boundary) = (0.0, 0u64);
    let mut cell = Vec::with_capacity(side * side);
    for b in 0..bv {
        for a in 0..bx {
            cell.clear();
            for j in b * side..(b + 1) * side {
                cell.extend_from_slice(&grid[j * nx + a * side..j * nx + (a + 1) * side]);
            }
            let h = entropy_of(&mut cell);
            if h > 0.0 {
                sum += h;
                boundary += 1;
            }
        }
    }
    let boxes = (bx * bv) as u64;
    Entropy {
        side,
        boxes,
        boundary_boxes: boundary,
        s_b: if boxes > 0 { sum / boxes as f64 } else { 0.0 },
        s_bb: if boundary > 0 {
            sum / boundary as f64
        } else {
            0.0
        },
    }
}

/// What the ball test says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    Smooth,
    Fractal,
    /// Too few discs on the boundary were found to say (fewer than a tenth of those asked).
    NoBoundary,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Smooth => "smooth",
            Verdict::Fractal => "fractal",
            Verdict::NoBoundary => "no boundary",
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct BallTest {
    pub radius: usize,
    /// Discs on the boundary that were averaged.
    pub balls: u64,
    pub s_bb: f64,
    /// The standard error of `s_bb`.
    pub sigma: f64,
    pub verdict: Verdict,
}

/// The ball test with `balls` discs of `radius` cells, their centres drawn from a ChaCha8
/// stream seeded with `seed` (at most 100 draws per disc asked).
pub fn ball_test(
    grid: &[u32],
    nx: usize,
    nv: usize,
    radius: usize,
    balls: usize,
    seed: u64,
) -> BallTest {
    assert!(grid.len() == nx * nv && radius >= 1);
    let mut found: Vec<f64> = Vec::with_capacity(balls);
    let fits = nx > 2 * radius && nv > 2 * radius;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let r = radius as i64;
    let mut disc = Vec::new();
    let mut tries = 0usize;
    while fits && found.len() < balls && tries < 100 * balls {
        tries += 1;
        let cx = radius + (rng.next_u64() % (nx - 2 * radius) as u64) as usize;
        let cv = radius + (rng.next_u64() % (nv - 2 * radius) as u64) as usize;
        disc.clear();
        for dj in -r..=r {
            for di in -r..=r {
                if di * di + dj * dj <= r * r {
                    let (i, j) = ((cx as i64 + di) as usize, (cv as i64 + dj) as usize);
                    disc.push(grid[j * nx + i]);
                }
            }
        }
        let h = entropy_of(&mut disc);
        if h > 0.0 {
            found.push(h);
        }
    }
    let n = found.len() as f64;
    let mean = found.iter().sum::<f64>() / n.max(1.0);
    let var = found.iter().map(|h| (h - mean) * (h - mean)).sum::<f64>() / (n - 1.0).max(1.0);
    let sigma = (var / n.max(1.0)).sqrt();
    let bias = 0.224 * libm::pow(radius as f64, -1.006);
    let verdict = if found.len() * 10 < balls || found.len() < 2 {
        Verdict::NoBoundary
    } else if mean < SMOOTH_BALL_ENTROPY - sigma || mean > SMOOTH_BALL_ENTROPY + sigma + bias {
        Verdict::Fractal
    } else {
        Verdict::Smooth
    };
    BallTest {
        radius,
        balls: found.len() as u64,
        s_bb: mean,
        sigma,
        verdict,
    }
}

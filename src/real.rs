//! The number type that the model's right-hand side and the RK4 step are written over:
//! `f64` for one trajectory, [`Wide`] for a group of lanes stepped together.
//!
//! Why a group type: the lane kernels step their lanes in groups
//! ([`crate::integrate::rk4::GROUP`]), each group through the one generic RK4 step as a
//! [`Wide`] value, instead of a loop over single lanes left for the compiler to vectorise,
//! which kept most operands in memory between operations. The compiler vectorises the loop
//! over the groups, so one register holds the same lane of several groups: several
//! independent RK4 chains in flight (docs/performance.md, "What the speed comes from").
//!
//! Each operation of [`Wide`] applies the same IEEE operation to every lane, so a lane of a
//! group gets the same bits as the `f64` version of the same formula: the grouping changes
//! the speed and nothing else.

use std::ops::{Add, Mul, Sub};

/// A value the model's formulas can be evaluated on, lane by lane.
pub trait Real: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    /// The constant `v` in every lane.
    fn splat(v: f64) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(v: f64) -> f64 {
        v
    }
}

/// `N` lanes, each an independent `f64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wide<const N: usize>(pub [f64; N]);

impl<const N: usize> Wide<N> {
    /// Lanes `first, first + stride, ..` (`N` of them) of `a`.
    #[inline(always)]
    pub fn load<const L: usize>(a: &[f64; L], first: usize, stride: usize) -> Self {
        let mut out = [0.0; N];
        for (j, o) in out.iter_mut().enumerate() {
            *o = a[first + j * stride];
        }
        Wide(out)
    }

    /// Writes the lanes back where [`Wide::load`] with the same `first` and `stride` took them.
    #[inline(always)]
    pub fn store<const L: usize>(self, a: &mut [f64; L], first: usize, stride: usize) {
        for (j, &o) in self.0.iter().enumerate() {
            a[first + j * stride] = o;
        }
    }
}

impl<const N: usize> Real for Wide<N> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Wide([v; N])
    }
}

macro_rules! lanewise {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for Wide<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                // A plain loop rather than `array::from_fn`, whose closure need not be
                // inlined into a kernel compiled for another instruction set.
                let mut out = self.0;
                for (j, r) in out.iter_mut().enumerate() {
                    *r = self.0[j] $op o.0[j];
                }
                Wide(out)
            }
        }
    };
}
lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);

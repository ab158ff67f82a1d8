//! The RK4 step, scalar and lane by lane, with the Coulomb part of friction as a
//! parameter so that paper mode and the event integrator share it.

use super::{Aligned, Batch, Lanes};
use crate::model::Model;
use crate::real::{Real, Wide};

/// How a step takes the Coulomb part `T0 sgn(y)` of friction.
pub trait Coulomb: Copy {
    fn term(self, m: &Model, y: f64) -> f64;
}

/// Paper mode: `T0 sgn(y)` at every stage, `sgn(0) = 0`.
#[derive(Debug, Clone, Copy, Default)]
pub struct BySign;

impl Coulomb for BySign {
    #[inline(always)]
    fn term(self, m: &Model, y: f64) -> f64 {
        m.coulomb(y)
    }
}

/// Slip mode `s`: the Coulomb part is `s T0` for the whole step, whatever `y` does, so
/// the right-hand side is smooth and RK4 keeps its order.
#[derive(Debug, Clone, Copy, Default)]
pub struct Fixed(pub f64);

impl Coulomb for Fixed {
    #[inline(always)]
    fn term(self, _m: &Model, _y: f64) -> f64 {
        self.0
    }
}

/// One RK4 step of size `h` for one trajectory; `c` holds `cos(omega t)` at the start,
/// middle and end of the step.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rk4_step<C: Coulomb>(
    m: &Model,
    coulomb: C,
    v_star: f64,
    gamma: f64,
    x: f64,
    v: f64,
    h: f64,
    c: [f64; 3],
) -> (f64, f64) {
    rk4(m, &coulomb, v_star, gamma, x, v, h, c)
}

/// The Coulomb part of friction for a value of `y`: a [`Coulomb`] rule for one trajectory,
/// a group of rules for a group of lanes (`make bench` gives it a counting number type,
/// to count the step's operations).
pub trait CoulombOf<R> {
    fn of(&self, m: &Model, y: R) -> R;
}

impl<C: Coulomb> CoulombOf<f64> for C {
    #[inline(always)]
    fn of(&self, m: &Model, y: f64) -> f64 {
        self.term(m, y)
    }
}

/// The rules of the `N` lanes `first, first + stride, ..`, one per lane.
struct Group<'a, C, const N: usize> {
    rules: &'a [C],
    first: usize,
    stride: usize,
}

impl<C: Coulomb, const N: usize> CoulombOf<Wide<N>> for Group<'_, C, N> {
    #[inline(always)]
    fn of(&self, m: &Model, y: Wide<N>) -> Wide<N> {
        let mut out = [0.0; N];
        for (j, o) in out.iter_mut().enumerate() {
            *o = self.rules[self.first + j * self.stride].term(m, y.0[j]);
        }
        Wide(out)
    }
}

/// `v'` at one stage; a function, not a closure, so that it is always inlined into the
/// kernel and compiled with the kernel's instruction set.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage<R: Real>(
    m: &Model,
    coulomb: &impl CoulombOf<R>,
    v_star: R,
    gamma: R,
    x: R,
    v: R,
    c: f64,
) -> R {
    m.accel_with(coulomb.of(m, v - v_star), x, v, v_star, gamma, R::splat(c))
}

/// The RK4 step itself, over one trajectory (`f64`) or a group of lanes ([`Wide`]). This is
/// the only copy of the step: [`rk4_step`] and [`step_lanes`] both call it.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rk4<R: Real>(
    m: &Model,
    coulomb: &impl CoulombOf<R>,
    v_star: R,
    gamma: R,
    x: R,
    v: R,
    h: f64,
    c: [f64; 3],
) -> (R, R) {
    let h2 = R::splat(0.5 * h);
    let k1x = v;
    let k1v = stage(m, coulomb, v_star, gamma, x, v, c[0]);
    let k2x = v + h2 * k1v;
    let k2v = stage(m, coulomb, v_star, gamma, x + h2 * k1x, k2x, c[1]);
    let k3x = v + h2 * k2v;
    let k3v = stage(m, coulomb, v_star, gamma, x + h2 * k2x, k3x, c[1]);
    let k4x = v + R::splat(h) * k3v;
    let k4v = stage(m, coulomb, v_star, gamma, x + R::splat(h) * k3x, k4x, c[2]);
    let (h6, two) = (R::splat(h / 6.0), R::splat(2.0));
    (
        x + h6 * (k1x + two * k2x + two * k3x + k4x),
        v + h6 * (k1v + two * k2v + two * k3v + k4v),
    )
}

/// Lanes stepped as one [`Wide`] group by [`step_lanes`]. Measured on AMD EPYC (Zen 4 with
/// AVX-512, and an AVX2-only EPYC): groups of 4 beat the per-lane loop that the compiler
/// vectorises itself and groups of 2, 8 and 16 (docs/performance.md).
pub const GROUP: usize = 4;

/// Advance `L` trajectories one step; lane `l` has belt speed `v_star[l]`, forcing
/// amplitude `gamma[l]` and Coulomb rule `coulomb[l]`. Lanes go through [`rk4`] in groups
/// of [`GROUP`] (a remainder one by one), with the same bits as [`rk4_step`] lane by lane:
/// which lanes share a group changes the speed only.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn step_lanes<const L: usize, C: Coulomb>(
    m: &Model,
    coulomb: &[C; L],
    v_star: &[f64; L],
    gamma: &[f64; L],
    x: &mut Aligned<[f64; L]>,
    v: &mut Aligned<[f64; L]>,
    h: f64,
    c: [f64; 3],
) {
    // Group `g` holds the lanes `g, g + S, g + 2S, ..` (`S` groups in all), not `GROUP`
    // neighbours: the compiler vectorises the loop over groups, so that each register holds
    // one lane of several groups (several RK4 chains in flight); with neighbouring lanes in a
    // group, that register is a strided gather, which took a transpose of each group's
    // operands on every load and store.
    let groups = L / GROUP;
    let grouped = groups * GROUP;
    for g in 0..groups {
        let (nx, nv) = rk4(
            m,
            &Group::<C, GROUP> {
                rules: coulomb,
                first: g,
                stride: groups,
            },
            Wide::load(v_star, g, groups),
            Wide::load(gamma, g, groups),
            Wide::load(x, g, groups),
            Wide::load(v, g, groups),
            h,
            c,
        );
        nx.store(x, g, groups);
        nv.store(v, g, groups);
    }
    for l in grouped..L {
        let (nx, nv) = rk4_step(m, coulomb[l], v_star[l], gamma[l], x[l], v[l], h, c);
        x[l] = nx;
        v[l] = nv;
    }
}

/// [`step_lanes`] carrying a tangent vector `(dx, dv)` per lane (see [`rk4_step_tangent`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn tangent_lanes<const L: usize, C: Coulomb>(
    m: &Model,
    coulomb: &[C; L],
    v_star: &[f64; L],
    gamma: &[f64; L],
    (x, v): (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
    (dx, dv): (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
    h: f64,
    c: [f64; 3],
) {
    for l in 0..L {
        ((x[l], v[l]), (dx[l], dv[l])) = rk4_step_tangent(
            m,
            coulomb[l],
            v_star[l],
            gamma[l],
            (x[l], v[l]),
            (dx[l], dv[l]),
            h,
            c,
        );
    }
}

/// `L` lanes in paper mode. Paper mode never really sticks, so its stick statistics are a
/// proxy: the time of the steps over which `y` changes sign or is zero, and the number of
/// runs of such steps that begin after `stats_from`.
///
/// The counters are `f64` (exact far beyond any step count) and the flags `0.0`/`1.0`, so
/// that the proxy runs in the same vector lanes as the step instead of in byte and 32-bit
/// lanes beside it: this bookkeeping in mixed lane types cost about 13% of the paper-mode
/// kernel (callgrind, against commit `2d96cad`).
#[repr(C, align(64))]
pub struct PaperLanes<const L: usize> {
    y: [f64; L],
    in_run: [f64; L],
    steps: [f64; L],
    runs: [f64; L],
    h: f64,
    stats_from: usize,
}

impl<const L: usize> Lanes<L> for PaperLanes<L> {
    fn start(b: &Batch<L>, _x: &[f64; L], v: &[f64; L], stats_from: usize) -> Self {
        PaperLanes {
            y: std::array::from_fn(|l| v[l] - b.v_star[l]),
            in_run: [0.0; L],
            steps: [0.0; L],
            runs: [0.0; L],
            h: b.time.h,
            stats_from,
        }
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // lane loops index several arrays alike
    fn step(
        &mut self,
        b: &Batch<L>,
        k: usize,
        x: &mut Aligned<[f64; L]>,
        v: &mut Aligned<[f64; L]>,
    ) {
        step_lanes(
            b.model,
            &[BySign; L],
            &b.v_star,
            &b.gamma,
            x,
            v,
            b.time.h,
            b.forcing.stage(k),
        );
        if k + 1 >= self.stats_from {
            let count = if k >= self.stats_from { 1.0 } else { 0.0 };
            for l in 0..L {
                let y = v[l] - b.v_star[l];
                let flag = if self.y[l] * y <= 0.0 { count } else { 0.0 };
                self.steps[l] += flag;
                self.runs[l] += flag * (1.0 - self.in_run[l]);
                self.in_run[l] = flag;
                self.y[l] = y;
            }
        }
    }

    #[inline(always)]
    fn step_tangent(
        &mut self,
        b: &Batch<L>,
        k: usize,
        state: (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
        tangent: (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
    ) {
        tangent_lanes(
            b.model,
            &[BySign; L],
            &b.v_star,
            &b.gamma,
            state,
            tangent,
            b.time.h,
            b.forcing.stage(k),
        );
    }

    fn peek(
        &self,
        b: &Batch<L>,
        k: usize,
        x: &[f64; L],
        v: &[f64; L],
        ts: f64,
    ) -> ([f64; L], [f64; L]) {
        let (mut sx, mut sv) = (Aligned(*x), Aligned(*v));
        let t = b.time.t(k);
        let dt = ts - t;
        if dt > 0.0 {
            let om = b.model.omega;
            let c = [
                libm::cos(om * t),
                libm::cos(om * (t + 0.5 * dt)),
                libm::cos(om * ts),
            ];
            step_lanes(
                b.model,
                &[BySign; L],
                &b.v_star,
                &b.gamma,
                &mut sx,
                &mut sv,
                dt,
                c,
            );
        }
        (sx.0, sv.0)
    }

    fn failed(&self) -> [bool; L] {
        [false; L]
    }

    fn stick(&self) -> ([f64; L], [u32; L]) {
        (
            std::array::from_fn(|l| self.steps[l] * self.h),
            std::array::from_fn(|l| self.runs[l] as u32),
        )
    }
}

/// [`rk4_step`] together with a tangent vector `(dx, dv)` of the same step, for the
/// variational equations `dx' = dv`, `dv' = (a - 3 b x^2) dx + eps (alpha - 3 beta y^2) dv`
/// (the Coulomb part is constant in a step, so it has no derivative). The state is the
/// same bits as [`rk4_step`]'s.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn rk4_step_tangent<C: Coulomb>(
    m: &Model,
    coulomb: C,
    v_star: f64,
    gamma: f64,
    (x, v): (f64, f64),
    (dx, dv): (f64, f64),
    h: f64,
    c: [f64; 3],
) -> ((f64, f64), (f64, f64)) {
    let h2 = 0.5 * h;
    let f =
        |x: f64, v: f64, c: f64| m.accel_with(coulomb.term(m, v - v_star), x, v, v_star, gamma, c);
    let jac = |x: f64, v: f64, dx: f64, dv: f64| {
        let y = v - v_star;
        (m.a - 3.0 * m.b * x * x) * dx + m.epsilon * (m.alpha - 3.0 * m.beta * y * y) * dv
    };
    let k1x = v;
    let k1v = f(x, v, c[0]);
    let (t1x, t1v) = (dv, jac(x, v, dx, dv));
    let (x2, v2) = (x + h2 * k1x, v + h2 * k1v);
    let k2x = v2;
    let k2v = f(x2, k2x, c[1]);
    let (d2x, d2v) = (dx + h2 * t1x, dv + h2 * t1v);
    let (t2x, t2v) = (d2v, jac(x2, v2, d2x, d2v));
    let (x3, v3) = (x + h2 * k2x, v + h2 * k2v);
    let k3x = v3;
    let k3v = f(x3, k3x, c[1]);
    let (d3x, d3v) = (dx + h2 * t2x, dv + h2 * t2v);
    let (t3x, t3v) = (d3v, jac(x3, v3, d3x, d3v));
    let (x4, v4) = (x + h * k3x, v + h * k3v);
    let k4x = v4;
    let k4v = f(x4, k4x, c[2]);
    let (d4x, d4v) = (dx + h * t3x, dv + h * t3v);
    let (t4x, t4v) = (d4v, jac(x4, v4, d4x, d4v));
    let h6 = h / 6.0;
    (
        (
            x + h6 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x),
            v + h6 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v),
        ),
        (
            dx + h6 * (t1x + 2.0 * t2x + 2.0 * t3x + t4x),
            dv + h6 * (t1v + 2.0 * t2v + 2.0 * t3v + t4v),
        ),
    )
}

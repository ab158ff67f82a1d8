//! The lane shortcut of `rk4-event`: every lane takes the ordinary RK4 step (or the stick
//! flow) together, and only a lane whose step shows an event is handed to the exact step
//! of the parent module, which does the same operations on an event-free step.

use super::{stages, step, Fixed, Mode, Params, StepLog, Zeno};
use crate::integrate::rk4::{step_lanes, tangent_lanes};
use crate::integrate::{Aligned, Batch, Lanes};
use crate::model::Point;

/// A tangent vector's lanes at the start of a step and where the step writes them.
type Tangent<'a, const L: usize> = (
    &'a [f64; L],
    &'a [f64; L],
    &'a mut [f64; L],
    &'a mut [f64; L],
);

/// `L` lanes under the event integrator: the [`Lanes`] of `rk4-event`, whose stick test
/// ([`EventLanes::settle`]) takes or skips `G` lanes together (one vector register of the
/// path, `crate::integrate::simd::STICK_GROUP_AVX512` and its siblings).
///
/// The modes are kept as three arrays of `f64` (side, and where and when the stick began)
/// and the per-step check ([`EventLanes::settle`]) works on `f64` lanes only, with selects
/// and no store under a condition: the check then compiles to vector code on AVX2 as on
/// AVX-512. With modes as an array of structs and `bool` event flags it compiled to a
/// scalar loop with a branch per lane, and the exact stick cost about 1.5 times paper mode.
#[repr(C, align(64))]
pub struct EventLanes<const L: usize, const G: usize> {
    side: [f64; L],
    x_e: [f64; L],
    t_e: [f64; L],
    coulomb: [Fixed; L],
    stick_time: [f64; L],
    zeno: [bool; L],
    stick_starts: [u32; L],
    stats_from: usize,
}

impl<const L: usize, const G: usize> EventLanes<L, G> {
    fn params(b: &Batch<L>, l: usize) -> Params {
        Params::new(
            *b.model,
            Point {
                v_star: b.v_star[l],
                gamma: b.gamma[l],
            },
        )
    }

    fn mode(&self, l: usize) -> Mode {
        Mode {
            side: self.side[l],
            x_e: self.x_e[l],
            t_e: self.t_e[l],
        }
    }

    fn set_mode(&mut self, b: &Batch<L>, l: usize, mode: Mode) {
        (self.side[l], self.x_e[l], self.t_e[l]) = (mode.side, mode.x_e, mode.t_e);
        self.coulomb[l] = Fixed(mode.side * b.model.t0);
    }

    /// Hand lane `l` to [`advance`] (or [`advance_tangent`] with `tangent`) for step `k`
    /// from `(x, v)`; `slipped` is the lane's RK4 step when it slips (the batch's).
    #[cold]
    #[inline(never)]
    fn resolve(
        &mut self,
        b: &Batch<L>,
        l: usize,
        k: usize,
        (x, v): (f64, f64),
        tangent: Option<&mut (f64, f64)>,
        slipped: Option<(f64, f64)>,
    ) -> (f64, f64) {
        let p = Self::params(b, l);
        let mut mode = self.mode(l);
        let mut log = StepLog::default();
        // The forcing table holds `stages(model, t_k, h)`, bit for bit.
        let within = (b.time.t(k), b.time.h, b.forcing.stage(k));
        match step(&p, &mut mode, x, v, within, &mut log, tangent, slipped) {
            Ok(xv) => {
                self.set_mode(b, l, mode);
                if k >= self.stats_from {
                    self.stick_time[l] += log.stick_time;
                    self.stick_starts[l] += log.stick_starts;
                }
                xv
            }
            Err(Zeno) => {
                // The lane stops here: NaN state, slip mode, so it never asks again.
                self.zeno[l] = true;
                self.set_mode(b, l, Mode::slip(1.0));
                (f64::NAN, f64::NAN)
            }
        }
    }
}

impl<const L: usize, const G: usize> EventLanes<L, G> {
    /// After the RK4 step of every lane: put the sticking lanes on the belt, count their
    /// stick time (when `stats`), and flag (`1.0`) the lanes whose step holds an event.
    #[inline(always)]
    fn settle(
        &mut self,
        b: &Batch<L>,
        k: usize,
        x: &mut [f64; L],
        v: &mut [f64; L],
        stats: bool,
    ) -> [f64; L] {
        let m = b.model;
        let (h, t, c) = (b.time.h, b.time.t(k), b.forcing.stage(k));
        let limit = m.static_limit();
        let count = if stats && k >= self.stats_from {
            h
        } else {
            0.0
        };
        let mut event = [0.0; L];
        // Group by group of `G` lanes: in a group where every lane slips only the
        // crossing test is left, as the stick part below would be computed and thrown away
        // (a slipping lane keeps its state and its stick time), and it costs about a third
        // of an RK4 step. A batch's lanes are neighbouring grid points, whose sticks come
        // and go together, so most groups take the short way even while some lane of the
        // batch sticks. Correctness does not rest on the grouping: a sticking lane that took
        // the short way would be flagged (its side is 0), and the exact step would take it.
        // An OR of compares, as in `resolve_events`, so that the test vectorises.
        for g in (0..L).step_by(G) {
            let lanes = g..(g + G).min(L);
            if !self.side[lanes.clone()]
                .iter()
                .fold(false, |a, &s| a | (s == 0.0))
            {
                for l in lanes {
                    let crosses = self.side[l] * (v[l] - b.v_star[l]) <= 0.0;
                    event[l] = if crosses { 1.0 } else { 0.0 };
                }
                continue;
            }
            // New arrays, not `x[l] = if .. { .. } else { x[l] }`: the compiler turns a
            // select of the old value back into a masked store.
            let (mut nx, mut nv) = ([0.0; G], [0.0; G]);
            for l in lanes.clone() {
                let md = Mode {
                    side: self.side[l],
                    x_e: self.x_e[l],
                    t_e: self.t_e[l],
                };
                let stick = md.side == 0.0;
                let vs = b.v_star[l];
                let x_mid = md.stuck_x(vs, t + 0.5 * h);
                let x_end = md.stuck_x(vs, t + h);
                let g_mid = m.applied(x_mid, b.gamma[l], c[1]).abs() - limit;
                let g_end = m.applied(x_end, b.gamma[l], c[2]).abs() - limit;
                let leaves = (g_mid > 0.0) | (g_end > 0.0);
                let crosses = md.side * (v[l] - vs) <= 0.0;
                let e = if stick { leaves } else { crosses };
                nx[l - g] = if stick { x_end } else { x[l] };
                nv[l - g] = if stick { vs } else { v[l] };
                self.stick_time[l] += if stick & !e { count } else { 0.0 };
                event[l] = if e { 1.0 } else { 0.0 };
            }
            let n = lanes.len();
            x[lanes.clone()].copy_from_slice(&nx[..n]);
            v[lanes].copy_from_slice(&nv[..n]);
        }
        event
    }

    /// Hand every flagged lane of step `k` to the exact step, from `(x0, v0)` (and the
    /// tangent `(dx0, dv0)` when given).
    #[inline(always)]
    fn resolve_events(
        &mut self,
        b: &Batch<L>,
        k: usize,
        event: &[f64; L],
        (x0, v0): (&[f64; L], &[f64; L]),
        (x, v): (&mut [f64; L], &mut [f64; L]),
        mut tangent: Option<Tangent<'_, L>>,
    ) {
        // An OR of compares, which vectorises (a `max` or a sum of f64 flags would be folded
        // one lane at a time, as the order of those operations is fixed).
        if !event.iter().fold(false, |a, &e| a | (e != 0.0)) {
            return;
        }
        for l in (0..L).filter(|&l| event[l] != 0.0) {
            match tangent.as_mut() {
                None => {
                    // A slipping lane's `(x, v)` is its RK4 step, which the exact step
                    // would take first (the settle keeps it).
                    let slipped = (self.side[l] != 0.0).then_some((x[l], v[l]));
                    (x[l], v[l]) = self.resolve(b, l, k, (x0[l], v0[l]), None, slipped);
                }
                Some((dx0, dv0, dx, dv)) => {
                    let mut d = (dx0[l], dv0[l]);
                    (x[l], v[l]) = self.resolve(b, l, k, (x0[l], v0[l]), Some(&mut d), None);
                    (dx[l], dv[l]) = d;
                }
            }
        }
    }
}

impl<const L: usize, const G: usize> Lanes<L> for EventLanes<L, G> {
    fn start(b: &Batch<L>, x: &[f64; L], v: &[f64; L], stats_from: usize) -> Self {
        let mut lanes = EventLanes {
            side: [1.0; L],
            x_e: [0.0; L],
            t_e: [0.0; L],
            coulomb: [Fixed(0.0); L],
            zeno: [false; L],
            stick_time: [0.0; L],
            stick_starts: [0; L],
            stats_from,
        };
        for l in 0..L {
            let mode = Self::params(b, l).start(x[l], v[l]);
            lanes.set_mode(b, l, mode);
        }
        lanes
    }

    #[inline(always)]
    fn step(
        &mut self,
        b: &Batch<L>,
        k: usize,
        x: &mut Aligned<[f64; L]>,
        v: &mut Aligned<[f64; L]>,
    ) {
        let (x0, v0) = (*x, *v);
        let c = b.forcing.stage(k);
        step_lanes(
            b.model,
            &self.coulomb,
            &b.v_star,
            &b.gamma,
            x,
            v,
            b.time.h,
            c,
        );
        let event = self.settle(b, k, x, v, true);
        self.resolve_events(b, k, &event, (&x0, &v0), (x, v), None);
    }

    #[inline(always)]
    fn step_tangent(
        &mut self,
        b: &Batch<L>,
        k: usize,
        (x, v): (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
        (dx, dv): (&mut Aligned<[f64; L]>, &mut Aligned<[f64; L]>),
    ) {
        let (x0, v0, dx0, dv0) = (*x, *v, *dx, *dv);
        tangent_lanes(
            b.model,
            &self.coulomb,
            &b.v_star,
            &b.gamma,
            (&mut *x, &mut *v),
            (&mut *dx, &mut *dv),
            b.time.h,
            b.forcing.stage(k),
        );
        for l in 0..L {
            // In stick the tangent is carried unchanged (dv is 0 there).
            if self.side[l] == 0.0 {
                (dx[l], dv[l]) = (dx0[l], dv0[l]);
            }
        }
        let event = self.settle(b, k, x, v, false);
        self.resolve_events(b, k, &event, (&x0, &v0), (x, v), Some((&dx0, &dv0, dx, dv)));
    }

    fn peek(
        &self,
        b: &Batch<L>,
        k: usize,
        x: &[f64; L],
        v: &[f64; L],
        ts: f64,
    ) -> ([f64; L], [f64; L]) {
        let (mut px, mut pv) = (*x, *v);
        let t = b.time.t(k);
        let dt = ts - t;
        // What `advance` evaluates first, once for the whole batch.
        let within = (t, dt, stages(b.model, t, dt));
        for l in 0..L {
            let mut mode = self.mode(l);
            let mut log = StepLog::default();
            (px[l], pv[l]) = step(
                &Self::params(b, l),
                &mut mode,
                x[l],
                v[l],
                within,
                &mut log,
                None,
                None,
            )
            .unwrap_or((f64::NAN, f64::NAN));
        }
        (px, pv)
    }

    fn failed(&self) -> [bool; L] {
        self.zeno
    }

    fn stick(&self) -> ([f64; L], [u32; L]) {
        (self.stick_time, self.stick_starts)
    }
}

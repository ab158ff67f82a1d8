//! The `rk4-event` integrator: against answers known in closed form and an independent
//! implementation of numerics.md §6 (`known`), the lane shortcut against the exact step
//! (`lanes`), and the exact ties and the guard of §6 (`edges`).

use stickslip::integrate::event::{advance, Mode, Params, StepLog};
use stickslip::model::Point;

mod edges;
mod known;
mod lanes;

const H: f64 = 3e-3;

/// Integrate one lane with the scalar event integrator over `steps` steps of `h`,
/// calling `each` after every step with (t, x, v, mode, log of the step); `t` is the end
/// of the step as the integrator takes it, `k h + h`.
fn run_lane(
    p: &Params,
    x0: f64,
    v0: f64,
    h: f64,
    steps: usize,
    mut each: impl FnMut(f64, f64, f64, &Mode, &StepLog),
) -> Mode {
    let mut mode = p.start(x0, v0);
    let (mut x, mut v) = (x0, v0);
    for k in 0..steps {
        let t = k as f64 * h;
        let mut log = StepLog::default();
        (x, v) = advance(p, &mut mode, x, v, t, h, &mut log).expect("no cascade");
        each(t + h, x, v, &mode, &log);
    }
    mode
}

/// Fig. 3 node (50, 30): a regular stick-slip cycle, one stick per forcing period.
const STICKING: Point = Point {
    v_star: 0.55,
    gamma: 0.45,
};

/* Fig. 3 with the exact stick phase (docs/numerics.md section 6), written plainly in C with
 * OpenMP: the baseline `make bench-c MODE=event` times against
 * `stickslip run experiments/fig3-event.json`.
 *
 * One grid point at a time, as fig3_paper.c, with the integrator of section 6: slip modes
 * s = +1 or -1 whose right-hand side has sgn(y) replaced by s; a step that leaves side s
 * (or ends on y = 0) is cut at the first y = 0 by bisection on the length of a partial RK4
 * step from the step's start, to 1e-13; there |F| <= eps T0 sticks, otherwise the mass slips
 * to the side of F. A stick holds x = x_e + v* (t - t_e) and v = v*, and ends at the first
 * time |F| passes eps T0, found by testing the middle and the end of each step and
 * bisecting in the first half-step that passes. Every event continues the same step in
 * the new mode, up to 64 per step. It shares no code with the kernel and locates events
 * by plain bisection where the kernel uses a bracketing secant, so it agrees with the
 * kernel on about 99.8% of the verdicts (the contract's figure for two locators); it prints
 * its number of chaotic points. Built with `-O2 -fopenmp -ffp-contract=off`.
 *
 * The parameters are experiments/fig3-event.json's. */
#include <math.h>
#include <stdio.h>

static const double A = 1.0, B = 1.0, ALPHA = 0.3, BETA = 0.3, T0 = 0.3, OMEGA = 2.0, EPS = 1.0;
static const double X0 = 1.0, V0 = 0.4, H = 0.003, T_END = 300.0, T_TRANSIENT = 150.0;
static const double W_ALPHA = 0.3333333333333333, DELTA_REL = 0.005;
static const int NV = 100, NG = 100;
static const double V_MAX = 1.1, G_MAX = 1.5;
static const double TOL = 1e-13;
static const int MAX_EVENTS = 64;

typedef struct {
    double x, v;
    int s; /* +1, -1: slip on that side; 0: stick */
    double xe, te; /* where the stick began */
} State;

/* Every force but friction. */
static double outer(double g, double x, double t) {
    return A * x - B * x * x * x + EPS * g * cos(OMEGA * t);
}

static double slip_force(double vs, double g, int s, double x, double v, double t) {
    double y = v - vs;
    return outer(g, x, t) - EPS * (T0 * s - ALPHA * y + BETA * y * y * y);
}

/* One RK4 step of length h in slip mode s from (x, v) at t. */
static void rk4(double vs, double g, int s, double h, double t, double *x, double *v) {
    double k1x = *v, k1v = slip_force(vs, g, s, *x, *v, t);
    double k2x = *v + h / 2.0 * k1v, k2v = slip_force(vs, g, s, *x + h / 2.0 * k1x, *v + h / 2.0 * k1v, t + 0.5 * h);
    double k3x = *v + h / 2.0 * k2v, k3v = slip_force(vs, g, s, *x + h / 2.0 * k2x, *v + h / 2.0 * k2v, t + 0.5 * h);
    double k4x = *v + h * k3v, k4v = slip_force(vs, g, s, *x + h * k3x, *v + h * k3v, t + h);
    double nx = *x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    double nv = *v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    *x = nx;
    *v = nv;
}

static int sign(double f) { return f > 0.0 ? 1 : (f < 0.0 ? -1 : 0); }

/* The rule at y = 0, at (x, t): stick, or slip to the side of F. */
static void at_zero(State *st, double vs, double g, double t) {
    double f = outer(g, st->x, t);
    st->v = vs;
    if (fabs(f) <= EPS * T0) {
        st->s = 0;
        st->xe = st->x;
        st->te = t;
    } else {
        st->s = sign(f);
    }
}

/* Whether a stick that began at (xe, te) still holds at t. */
static int holds(const State *st, double vs, double g, double t) {
    return fabs(outer(g, st->xe + vs * (t - st->te), t)) <= EPS * T0;
}

/* Advance st from t over the step [t, t1]; returns 0, or 1 on a Zeno-like cascade. */
static int step(State *st, double vs, double g, double t, double t1) {
    for (int events = 0; events <= MAX_EVENTS; events++) {
        double len = t1 - t;
        if (len <= 0.0) return 0;
        if (st->s != 0) {
            double x = st->x, v = st->v;
            rk4(vs, g, st->s, len, t, &x, &v);
            if (st->s * (v - vs) > 0.0) {
                st->x = x;
                st->v = v;
                return 0;
            }
            double lo = 0.0, hi = len;
            while (hi - lo > TOL) {
                double mid = 0.5 * (lo + hi), xm = st->x, vm = st->v;
                rk4(vs, g, st->s, mid, t, &xm, &vm);
                if (st->s * (vm - vs) > 0.0) lo = mid; else hi = mid;
            }
            double xe = st->x, ve = st->v;
            rk4(vs, g, st->s, hi, t, &xe, &ve);
            st->x = xe;
            t = (hi == len) ? t1 : t + hi;
            at_zero(st, vs, g, t);
        } else {
            double mid = 0.5 * (t + t1), lo, hi;
            if (!holds(st, vs, g, mid)) {
                lo = t;
                hi = mid;
            } else if (!holds(st, vs, g, t1)) {
                lo = mid;
                hi = t1;
            } else {
                st->x = st->xe + vs * (t1 - st->te);
                st->v = vs;
                return 0;
            }
            while (hi - lo > TOL) {
                double m = 0.5 * (lo + hi);
                if (holds(st, vs, g, m)) lo = m; else hi = m;
            }
            st->x = st->xe + vs * (hi - st->te);
            st->v = vs;
            st->s = sign(outer(g, st->x, hi));
            t = hi;
        }
    }
    return 1;
}

static State start(double vs, double g, double x0, double v0) {
    State st = {x0, v0, sign(v0 - vs), x0, 0.0};
    if (st.s == 0) at_zero(&st, vs, g, 0.0);
    return st;
}

/* 1 if the point is chaotic by condition 4, else 0 (a Zeno-like cascade counts as 0). */
static int verdict(double vs, double g) {
    long n = lround(T_END / H), k1 = lround(T_TRANSIENT / H);
    State r = start(vs, g, X0, V0);
    double lo = INFINITY, hi = -INFINITY;
    for (long k = 0; k <= n; k++) {
        if (k >= k1) {
            lo = fmin(lo, r.x);
            hi = fmax(hi, r.x);
        }
        if (k < n && step(&r, vs, g, k * H, (k + 1) * H)) return 0;
    }
    double a = (hi - lo) / 2.0;
    State ref = start(vs, g, X0, V0), nb = start(vs, g, X0 + DELTA_REL * a, V0);
    for (long k = 0; k <= n; k++) {
        if (k >= k1 && fabs(ref.x - nb.x) > W_ALPHA * a) return 1;
        if (k < n) {
            if (step(&ref, vs, g, k * H, (k + 1) * H)) return 0;
            if (step(&nb, vs, g, k * H, (k + 1) * H)) return 0;
        }
    }
    return 0;
}

int main(void) {
    int chaotic = 0;
#pragma omp parallel for schedule(dynamic, 16) reduction(+ : chaotic)
    for (int id = 0; id < NV * NG; id++) {
        int i = id % NV + 1, j = id / NV + 1;
        chaotic += verdict(V_MAX * i / NV, G_MAX * j / NG);
    }
    printf("%d chaotic of %d\n", chaotic, NV * NG);
    return 0;
}

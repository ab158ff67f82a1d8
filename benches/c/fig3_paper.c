/* Fig. 3 in paper mode (docs/numerics.md sections 1-5), written plainly in C with OpenMP:
 * the baseline `make bench-c` times against `stickslip run experiments/fig3.json`.
 *
 * One grid point at a time, cos(omega t) at every RK4 stage, three integrations per point
 * (the reference for the amplitude A, then reference and neighbour together, stopping at
 * divergence), points shared among threads by OpenMP. It is the same algorithm as the
 * tests' reference model (tests/it/common/reference.rs) and shares no code with the
 * kernel. Built with `-O2 -fopenmp -ffp-contract=off`, so no multiply-add is fused and its
 * verdicts can be compared with the kernel's: it prints the number of chaotic points.
 *
 * The parameters are experiments/fig3.json's. */
#include <math.h>
#include <stdio.h>

static const double A = 1.0, B = 1.0, ALPHA = 0.3, BETA = 0.3, T0 = 0.3, OMEGA = 2.0, EPS = 1.0;
static const double X0 = 1.0, V0 = 0.4, H = 0.003, T_END = 300.0, T_TRANSIENT = 150.0;
static const double W_ALPHA = 0.3333333333333333, DELTA_REL = 0.005;
static const int NV = 100, NG = 100;
static const double V_MAX = 1.1, G_MAX = 1.5;

static double force(double vs, double g, double x, double v, double t) {
    double y = v - vs;
    double sgn = y > 0.0 ? 1.0 : (y < 0.0 ? -1.0 : 0.0);
    return A * x - B * x * x * x + EPS * (g * cos(OMEGA * t) - (T0 * sgn - ALPHA * y + BETA * y * y * y));
}

static void rk4(double vs, double g, double *x, double *v, double t) {
    double k1x = *v, k1v = force(vs, g, *x, *v, t);
    double k2x = *v + H / 2.0 * k1v, k2v = force(vs, g, *x + H / 2.0 * k1x, *v + H / 2.0 * k1v, t + 0.5 * H);
    double k3x = *v + H / 2.0 * k2v, k3v = force(vs, g, *x + H / 2.0 * k2x, *v + H / 2.0 * k2v, t + 0.5 * H);
    double k4x = *v + H * k3v, k4v = force(vs, g, *x + H * k3x, *v + H * k3v, t + H);
    double nx = *x + H / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    double nv = *v + H / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    *x = nx;
    *v = nv;
}

/* 1 if the point is chaotic by condition 4, else 0. */
static int verdict(double vs, double g) {
    long n = lround(T_END / H), k1 = lround(T_TRANSIENT / H);
    double x = X0, v = V0, lo = INFINITY, hi = -INFINITY;
    for (long k = 0; k <= n; k++) {
        if (k >= k1) {
            lo = fmin(lo, x);
            hi = fmax(hi, x);
        }
        if (k < n) rk4(vs, g, &x, &v, k * H);
    }
    double a = (hi - lo) / 2.0;
    double xr = X0, vr = V0, xn = X0 + DELTA_REL * a, vn = V0;
    for (long k = 0; k <= n; k++) {
        if (k >= k1 && fabs(xr - xn) > W_ALPHA * a) return 1;
        if (k < n) {
            rk4(vs, g, &xr, &vr, k * H);
            rk4(vs, g, &xn, &vn, k * H);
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

/* The straightforward C loop of one full control step of the paper's
 * experiment, for comparison with `cargo bench --bench simulation`:
 *
 *   encoder count c = floor(q / R), the backward search by the plain scan
 *   (s = 100, m = 200), the decomposition law of the paper's section 3 (adaptive and
 *   robust terms), and the rigid plant of eq. 13 with the position-dependent
 *   friction, integrated by `substeps` classical RK4 sub-steps with the stops
 *   located by bisection on the sub-step length and the stick rule of docs/method.rst,
 *   "Discrete-time semantics".
 *
 * It runs the 8 s experiment (cosine reference, 1 kHz) repeatedly and prints
 * ns per step, the fastest run and the mean of all (compare the fastest with
 * divan's "fastest", the mean with its "mean": the machine is shared), and
 * the RMS tracking error in counts, which must come out at about 10 (the same
 * semantics as the Rust loop).
 *
 * Build and run: benches/c_reference/run.sh closed-loop [substeps ...]
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

/* Table 1, Table 2 and the paper preset's choices (docs/method.rst, "The paper
 * preset"); repeated here only because this stand-alone timing program cannot
 * read rust/core/src/preset.rs. */
#define M_INERTIA 0.76
#define B_VISC 3.67
#define F_C 2.64
#define F_S 5.27
#define F_T 40.0
#define RIPPLE_W 0.1
#define RIPPLE_K (2.0 * M_PI / 1e-3)
#define PERIOD 1e-3
#define PPR 1024000.0
#define S_PULSES 100
#define M_STEPS 200
#define LAMBDA 200.0
#define KAPPA 160.0
#define EPS 0.1
#define EPS_P 0.05
#define RHO 1.0
#define AMP 0.003
#define OMEGA (0.5 * M_PI)

static double sgn(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

static double accel(double q, double v, double s, double tau) {
    double fr = B_VISC * v + s * (F_C + F_S * exp(-F_T * v * v) + RIPPLE_W * sin(RIPPLE_K * q));
    return (tau - fr) / M_INERTIA;
}

static void rk4(double *q, double *v, double s, double tau, double h) {
    double hh = 0.5 * h, h6 = h / 6.0, q0 = *q, v0 = *v;
    double a1 = accel(q0, v0, s, tau);
    double q2 = q0 + hh * v0, v2 = v0 + hh * a1;
    double a2 = accel(q2, v2, s, tau);
    double q3 = q0 + hh * v2, v3 = v0 + hh * a2;
    double a3 = accel(q3, v3, s, tau);
    double q4 = q0 + h * v3, v4 = v0 + h * a3;
    double a4 = accel(q4, v4, s, tau);
    *q = q0 + h6 * (v0 + 2.0 * (v2 + v3) + v4);
    *v = v0 + h6 * (a1 + 2.0 * (a2 + a3) + a4);
}

typedef struct {
    double q, v;
    int stuck;
} plant;

/* Hold tau over PERIOD: RK4 sub-steps while sliding, a located stop when the
 * velocity reaches zero inside a sub-step, the stick rule at rest. */
static void plant_step(plant *p, double tau, int n) {
    double h = PERIOD / n, left = PERIOD;
    while (left > 1e-15) {
        if (p->v == 0.0) {
            double rest = F_C + F_S + RIPPLE_W * sin(RIPPLE_K * p->q);
            if (fabs(tau) <= rest) { p->stuck = 1; return; }  /* sticks to the end */
        }
        p->stuck = 0;
        double s = p->v != 0.0 ? sgn(p->v) : sgn(tau);
        double hs = h < left ? h : left;
        double q = p->q, v = p->v;
        rk4(&q, &v, s, tau, hs);
        if (v * s > 0) { p->q = q; p->v = v; left -= hs; continue; }
        /* The velocity reached zero inside the sub-step: bisect its length. */
        double lo = 0.0, hi = hs;
        for (int it = 0; it < 50 && hi - lo > 1e-12 * hs; it++) {
            double mid = 0.5 * (lo + hi), qm = p->q, vm = p->v;
            rk4(&qm, &vm, s, tau, mid);
            if (vm * s > 0) lo = mid; else hi = mid;
        }
        rk4(&p->q, &p->v, s, tau, hi);
        p->v = 0.0;
        left -= hi;
    }
}

int main(int argc, char **argv) {
    const double R = 2.0 * M_PI / PPR;
    const int repeats = 200, steps = 8000;
    for (int a = 1; a < argc || a == 1; a++) {
        int n = argc > 1 ? atoi(argv[a]) : 10;
        double sq = 0.0, best = 1e300;
        struct timespec t0, t1, r0, r1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (int rep = 0; rep < repeats; rep++) {
            clock_gettime(CLOCK_MONOTONIC, &r0);
            plant p = {0.0, 0.0, 1};
            long hist[M_STEPS];
            double integral[4] = {0, 0, 0, 0};
            sq = 0.0;
            for (int k = 0; k < steps; k++) {
                double t = k * PERIOD;
                long c = (long)floor(p.q / R);
                double vhat = 0.0;
                if (k > 0) {
                    int h = k < M_STEPS ? k : M_STEPS, j = 1;
                    long old = hist[(k - 1) % M_STEPS];
                    while (j < h && labs(c - old) < S_PULSES) { j++; old = hist[(k - j) % M_STEPS]; }
                    vhat = (double)(c - old) * R / (j * PERIOD);
                }
                hist[k % M_STEPS] = c;
                double theta = c * R;
                double qr = AMP * (1 - cos(OMEGA * t)), vr = AMP * OMEGA * sin(OMEGA * t);
                double ar = AMP * OMEGA * OMEGA * cos(OMEGA * t);
                double e = theta - qr, ed = vhat - vr, r = ed + LAMBDA * e;
                double acc = ar - 2 * LAMBDA * ed - LAMBDA * LAMBDA * e;
                double sg = sgn(vhat), ex = exp(-F_T * vhat * vhat);
                double tau = M_INERTIA * acc + B_VISC * vhat + (F_C + F_S * ex) * sg;
                double y[4] = {vhat, sg, ex * sg, -F_S * vhat * vhat * ex * sg};
                double rho[4] = {0.1 * B_VISC, 0.1 * F_C, 0.1 * F_S, 0.1 * F_T};
                for (int i = 0; i < 4; i++) {
                    double f = y[i] * r;
                    integral[i] += PERIOD * f;
                    double upv = -rho[i] * (fabs(f) >= EPS_P ? sgn(f) : f / EPS_P);
                    tau += y[i] * (-KAPPA * integral[i] + upv);
                }
                tau += -RHO * (fabs(r) >= EPS ? sgn(r) : r / EPS);
                sq += (p.q - qr) * (p.q - qr);
                plant_step(&p, tau, n);
            }
            clock_gettime(CLOCK_MONOTONIC, &r1);
            double run = (r1.tv_sec - r0.tv_sec) * 1e9 + (r1.tv_nsec - r0.tv_nsec);
            if (run < best) best = run;
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / ((double)repeats * steps);
        printf("C closed loop, %2d RK4 sub-steps: fastest %7.1f ns/step, mean %7.1f (RMS error %.2f counts)\n",
               n, best / steps, ns, sqrt(sq / steps) / R);
        if (argc <= 1) break;
    }
    return 0;
}

/* The straightforward C loop of one plant step: dt = 1 ms held torque,
 * `substeps` classical RK4 sub-steps of the rigid joint of eq. 13 sliding
 * (sgn(qd) frozen over the sub-step), paper friction and ripple. Each RK4
 * stage evaluates one exp (Stribeck) and one sin (ripple): the same arithmetic
 * as the Rust plant's sliding step. Stop location is not included (the
 * benchmark slides steadily at 0.5 rad/s, where the Rust plant never needs it).
 *
 * Build and run: benches/c_reference/run.sh  (gcc -O2).
 * Output: ns per step for each sub-step count given on the command line.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

typedef struct {
    double b, fc, fs, ft, w, k, phi, inv_m;
} model;

static double accel(const model *m, double q, double v, double s, double tau) {
    double fr = m->b * v + s * (m->fc + m->fs * exp(-m->ft * v * v) + m->w * sin(m->k * q + m->phi));
    return (tau - fr) * m->inv_m;
}

static void step(const model *m, double *q, double *v, double tau, double dt, int n) {
    double h = dt / n, hh = 0.5 * h, h6 = h / 6.0;
    for (int i = 0; i < n; i++) {
        double s = *v > 0 ? 1.0 : (*v < 0 ? -1.0 : 0.0);
        double q0 = *q, v0 = *v;
        double a1 = accel(m, q0, v0, s, tau);
        double q2 = q0 + hh * v0, v2 = v0 + hh * a1;
        double a2 = accel(m, q2, v2, s, tau);
        double q3 = q0 + hh * v2, v3 = v0 + hh * a2;
        double a3 = accel(m, q3, v3, s, tau);
        double q4 = q0 + h * v3, v4 = v0 + h * a3;
        double a4 = accel(m, q4, v4, s, tau);
        *q = q0 + h6 * (v0 + 2.0 * (v2 + v3) + v4);
        *v = v0 + h6 * (a1 + 2.0 * (a2 + a3) + a4);
    }
}

int main(int argc, char **argv) {
    /* Table 1 and the ripple of the paper preset (rust/core/src/preset.rs); kept
     * here only because this stand-alone timing program cannot read it. */
    model m = {3.67, 2.64, 5.27, 40.0, 0.1, 2.0 * M_PI / 1e-3, 0.0, 1.0 / 0.76};
    double v_ss = 0.5;
    double tau = m.b * v_ss + m.fc + m.fs * exp(-m.ft * v_ss * v_ss);
    long steps = 2000000;
    for (int a = 1; a < argc || a == 1; a++) {
        int n = argc > 1 ? atoi(argv[a]) : 10;
        double q = 0.0, v = v_ss;
        struct timespec t0, t1;
        for (long k = 0; k < steps / 10; k++) step(&m, &q, &v, tau, 1e-3, n); /* warm-up */
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (long k = 0; k < steps; k++) step(&m, &q, &v, tau, 1e-3, n);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        double ns = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / steps;
        printf("C reference, %2d RK4 sub-steps, sliding: %7.1f ns/step (q=%.6f v=%.6f)\n", n, ns, q, v);
        if (argc <= 1) break;
    }
    return 0;
}

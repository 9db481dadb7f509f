/* Driver for dyngen's generated C (see common.h for the command line).
 * dyngen_robots.inc (written by bench/compare.py) includes the generated headers and
 * defines ROBOTS[] with each robot's functions (the frame functions are those of its tip). */
#define _POSIX_C_SOURCE 199309L
#include "common.h"

typedef void (*fn_q)(const double *, double *);
typedef void (*fn_qv)(const double *, const double *, double *);
typedef void (*fn_qva)(const double *, const double *, const double *, double *);
typedef void (*fn_qva2)(const double *, const double *, const double *, double *, double *);
typedef void (*fn_qv4)(const double *, const double *, double *, double *, double *, double *);

struct robot {
    const char *name;
    int dof;
    fn_q mass_matrix;
    fn_qv coriolis_matrix;
    fn_qv coriolis_vector;
    fn_q gravity;
    fn_qva inverse_dynamics;
    fn_qv bias_torques;
    fn_q pose;
    fn_q jacobian;
    fn_q jacobian_local;
    fn_qv jacobian_dot_qd;
    fn_qva2 inverse_dynamics_derivatives;
    fn_qva2 forward_dynamics_derivatives;
    fn_q mass_matrix_inverse;
    fn_qv4 control_terms;
};

#include "dyngen_robots.inc"

static const struct robot *R;
static int DOF, MASK;
static double *Q, *QD, *QDD;
static double OUT[64 * 64 + 7 * 64 + 16];

/* The control terms B, h, T, J one after the other in out (see func_outlen). */
static void control_terms(const double *q, const double *qd, double *out) {
    const int n = DOF;
    R->control_terms(q, qd, out, out + n * n, out + n * n + n, out + n * n + n + 16);
}

/* N calls of function f starting at state offset start; returns a value that depends on every call. */
static double run(int f, long n, long start) {
    double acc = 0.0;
    const int last = func_outlen(f, DOF) - 1;
    switch (f) {
#define LOOP(CALL)                                                  \
    for (long i = start; i < start + n; ++i) {                      \
        const long k = (i & MASK) * DOF;                            \
        CALL;                                                       \
        acc += OUT[0] + OUT[last];                                  \
    }                                                               \
    break;
    case 0: LOOP(R->mass_matrix(Q + k, OUT))
    case 1: LOOP(R->coriolis_matrix(Q + k, QD + k, OUT))
    case 2: LOOP(R->coriolis_vector(Q + k, QD + k, OUT))
    case 3: LOOP(R->gravity(Q + k, OUT))
    case 4: LOOP(R->inverse_dynamics(Q + k, QD + k, QDD + k, OUT))
    case 5: LOOP(R->bias_torques(Q + k, QD + k, OUT))
    case 6: LOOP(R->pose(Q + k, OUT))
    case 7: LOOP(R->jacobian(Q + k, OUT))
    case 8: LOOP(R->jacobian_local(Q + k, OUT))
    case 9: LOOP(R->jacobian_dot_qd(Q + k, QD + k, OUT))
    case 10: LOOP(R->inverse_dynamics_derivatives(Q + k, QD + k, QDD + k, OUT, OUT + DOF * DOF))
    case 11: LOOP(R->forward_dynamics_derivatives(Q + k, QD + k, QDD + k, OUT, OUT + DOF * DOF))
    case 12: LOOP(R->mass_matrix_inverse(Q + k, OUT))
    case 13: LOOP(control_terms(Q + k, QD + k, OUT))
#undef LOOP
    }
    return acc;
}

/* Outputs at state k into out (matrices row-major; "nle" is C qd + G + tau_f: bias_torques;
 * forward_dynamics_derivatives gets the state's qdd vector as tau). */
static void eval(int f, int k, double *out) {
    const double *q = Q + k * DOF, *qd = QD + k * DOF, *qdd = QDD + k * DOF;
    switch (f) {
    case 0: R->mass_matrix(q, out); break;
    case 1: R->coriolis_matrix(q, qd, out); break;
    case 2: R->coriolis_vector(q, qd, out); break;
    case 3: R->gravity(q, out); break;
    case 4: R->inverse_dynamics(q, qd, qdd, out); break;
    case 5: R->bias_torques(q, qd, out); break;
    case 6: R->pose(q, out); break;
    case 7: R->jacobian(q, out); break;
    case 8: R->jacobian_local(q, out); break;
    case 9: R->jacobian_dot_qd(q, qd, out); break;
    case 10: R->inverse_dynamics_derivatives(q, qd, qdd, out, out + DOF * DOF); break;
    case 11: R->forward_dynamics_derivatives(q, qd, qdd, out, out + DOF * DOF); break;
    case 12: R->mass_matrix_inverse(q, out); break;
    case 13: control_terms(q, qd, out); break;
    }
}

int main(int argc, char **argv) {
    if (argc < 4) {
        fprintf(stderr, "usage: %s ROBOT STATES time BATCHES CALLS | run FUNCTION N | values K OUT\n", argv[0]);
        return 2;
    }
    for (size_t r = 0; r < sizeof ROBOTS / sizeof ROBOTS[0]; ++r)
        if (strcmp(ROBOTS[r].name, argv[1]) == 0) R = &ROBOTS[r];
    if (!R) {
        fprintf(stderr, "unknown robot %s\n", argv[1]);
        return 2;
    }
    DOF = R->dof;
    MASK = read_states(argv[2], DOF, &Q, &QD, &QDD) - 1;
    double acc = 0.0;
    if (strcmp(argv[3], "time") == 0 && argc == 6) {
        const int batches = atoi(argv[4]);
        const long calls = atol(argv[5]);
        double *t = (double *)malloc(sizeof(double) * batches);
        for (int f = 0; f < NFUNC; ++f) {
            acc += run(f, calls, 0); /* warm-up */
            for (int b = 0; b < batches; ++b) {
                const double t0 = now_ns();
                acc += run(f, calls, (long)b * calls);
                t[b] = (now_ns() - t0) / (double)calls;
            }
            qsort(t, batches, sizeof(double), cmp_double);
            printf("%s %.3f %.3f\n", FUNC_NAMES[f], t[batches / 2], t[0]);
        }
        free(t);
    } else if (strcmp(argv[3], "run") == 0 && argc == 6) {
        acc = run(func_index(argv[4]), atol(argv[5]), 0);
    } else if (strcmp(argv[3], "values") == 0 && argc == 6) {
        const int count = atoi(argv[4]);
        FILE *fp = fopen(argv[5], "w");
        for (int f = 0; f < NFUNC; ++f)
            for (int k = 0; k < count; ++k) {
                eval(f, k & MASK, OUT);
                fprintf(fp, "%s %d", FUNC_NAMES[f], k);
                for (int j = 0; j < func_outlen(f, DOF); ++j) fprintf(fp, " %.17g", OUT[j]);
                fprintf(fp, "\n");
            }
        fclose(fp);
    } else {
        fprintf(stderr, "bad arguments\n");
        return 2;
    }
    fprintf(stderr, "checksum %.17g\n", acc);
    return 0;
}

/* Shared by the dyngen C driver and the Pinocchio C++ driver (bench/compare.py).
 *
 *   DRIVER ROBOT STATES time BATCHES CALLS   median and min ns per call of every function
 *   DRIVER ROBOT STATES run FUNCTION N       N calls of one function (for callgrind)
 *   DRIVER ROBOT STATES values K OUT         outputs at the first K states, one line each
 *
 * STATES is a text file "count dof" then count lines of q, qd, qdd (3*dof numbers);
 * count is a power of two, and call i uses state i & (count - 1).
 */
#ifndef BENCH_COMMON_H
#define BENCH_COMMON_H

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* 0-5: the dynamics; 6-9: the tip frame's kinematics; 10-12: derivatives of the dynamics;
 * 13: the control terms B, h, T, J of the tip frame in one call.
 * forward_dynamics_derivatives takes the state's third vector as tau. */
#define NFUNC 14
static const char *const FUNC_NAMES[NFUNC] = {
    "mass_matrix", "coriolis_matrix", "coriolis_vector", "gravity", "inverse_dynamics", "nle",
    "pose", "jacobian", "jacobian_local", "jacobian_dot_qd",
    "inverse_dynamics_derivatives", "forward_dynamics_derivatives", "mass_matrix_inverse",
    "control_terms",
};

static int func_index(const char *name) {
    for (int f = 0; f < NFUNC; ++f)
        if (strcmp(name, FUNC_NAMES[f]) == 0) return f;
    fprintf(stderr, "unknown function %s\n", name);
    exit(2);
}

/* Output length of function f for a robot with n joints: pose 4x4, Jacobians 6xn, Jdot qd 6,
 * the two derivative functions two n x n matrices one after the other (d/dq, then d/dqd), the
 * control terms B (n x n), h (n), T (4x4) and J (6xn) one after the other. */
static int func_outlen(int f, int n) {
    switch (f) {
    case 0: case 1: case 12: return n * n;
    case 6: return 16;
    case 7: case 8: return 6 * n;
    case 9: return 6;
    case 10: case 11: return 2 * n * n;
    case 13: return n * n + n + 16 + 6 * n;
    default: return n;
    }
}

static double now_ns(void) {
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e9 + (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Reads the states file into freshly allocated q, qd, qdd (count x dof each). */
static int read_states(const char *path, int dof, double **q, double **qd, double **qdd) {
    FILE *fp = fopen(path, "r");
    int count, n;
    if (!fp || fscanf(fp, "%d %d", &count, &n) != 2 || n != dof || count <= 0 || (count & (count - 1))) {
        fprintf(stderr, "%s: cannot read states for %d joints\n", path, dof);
        exit(2);
    }
    *q = (double *)malloc(sizeof(double) * count * dof);
    *qd = (double *)malloc(sizeof(double) * count * dof);
    *qdd = (double *)malloc(sizeof(double) * count * dof);
    for (int k = 0; k < count; ++k) {
        double *rows[3] = {*q + k * dof, *qd + k * dof, *qdd + k * dof};
        for (int r = 0; r < 3; ++r)
            for (int j = 0; j < dof; ++j)
                if (fscanf(fp, "%lf", &rows[r][j]) != 1) {
                    fprintf(stderr, "%s: short file\n", path);
                    exit(2);
                }
    }
    fclose(fp);
    return count;
}

#endif

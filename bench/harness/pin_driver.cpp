// Driver for Pinocchio (see common.h for the command line). pin_models.inc (written by
// bench/compare.py from bench/pinocchio_model.py) defines MODELS[]: each robot's Model
// built with the same numeric joint placements and joint-frame inertias as in Python.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>

#include <vector>

#include "common.h"

struct ModelEntry {
  const char *name;
  void (*build)(pinocchio::Model &);
  const double *friction;  // F_v, F_c+, F_c- per joint, or nullptr: dyngen's tau includes it, rnea does not
};

#include "pin_models.inc"

using pinocchio::Data;
using pinocchio::Model;

static Model *M, *M0;   // M0: the same model without gravity, for C(q, qd) qd = rnea(q, qd, 0)
static Data *D, *D0;
static int DOF, MASK;
static std::vector<Eigen::VectorXd> Q, QD, QDD;
static Eigen::VectorXd ZERO;
static const double *FR;

// tau += F_v qd + F_c+ (qd > 0), F_v qd - F_c- (qd < 0), as dyngen's inverse dynamics.
static inline void add_friction(Eigen::VectorXd &tau, const Eigen::VectorXd &qd) {
  for (int j = 0; j < DOF; ++j) {
    const double v = qd[j];
    tau[j] += FR[3 * j] * v + (v > 0 ? FR[3 * j + 1] : v < 0 ? -FR[3 * j + 2] : 0.0);
  }
}

// N calls of function f starting at state offset start; returns a value that depends on every call.
static double run(int f, long n, long start) {
  double acc = 0.0;
  const int last = DOF - 1;
  switch (f) {
#define LOOP(EXPR)                                               \
  for (long i = start; i < start + n; ++i) {                     \
    const long k = i & MASK;                                     \
    EXPR;                                                        \
  }                                                              \
  break;
    case 0: LOOP(pinocchio::crba(*M, *D, Q[k]); acc += D->M(0, 0) + D->M(last, last))
    case 1: LOOP(pinocchio::computeCoriolisMatrix(*M, *D, Q[k], QD[k]); acc += D->C(0, 0) + D->C(last, last))
    case 2: LOOP(pinocchio::rnea(*M0, *D0, Q[k], QD[k], ZERO); acc += D0->tau[0] + D0->tau[last])
    case 3: LOOP(pinocchio::computeGeneralizedGravity(*M, *D, Q[k]); acc += D->g[0] + D->g[last])
    case 4:
      if (FR) {
        LOOP(pinocchio::rnea(*M, *D, Q[k], QD[k], QDD[k]); add_friction(D->tau, QD[k]); acc += D->tau[0] + D->tau[last])
      } else {
        LOOP(pinocchio::rnea(*M, *D, Q[k], QD[k], QDD[k]); acc += D->tau[0] + D->tau[last])
      }
      break;
    case 5:
      if (FR) {
        LOOP(pinocchio::nonLinearEffects(*M, *D, Q[k], QD[k]); add_friction(D->nle, QD[k]); acc += D->nle[0] + D->nle[last])
      } else {
        LOOP(pinocchio::nonLinearEffects(*M, *D, Q[k], QD[k]); acc += D->nle[0] + D->nle[last])
      }
      break;
#undef LOOP
  }
  return acc;
}

// Outputs at state k, row-major; the mass matrix with its lower triangle filled from the upper.
static void eval(int f, int k, double *out) {
  Eigen::MatrixXd m;
  switch (f) {
    case 0:
      m = pinocchio::crba(*M, *D, Q[k]);
      m.triangularView<Eigen::StrictlyLower>() = m.transpose().triangularView<Eigen::StrictlyLower>();
      break;
    case 1: m = pinocchio::computeCoriolisMatrix(*M, *D, Q[k], QD[k]); break;
    case 2: m = pinocchio::rnea(*M0, *D0, Q[k], QD[k], ZERO); break;
    case 3: m = pinocchio::computeGeneralizedGravity(*M, *D, Q[k]); break;
    case 4:
      pinocchio::rnea(*M, *D, Q[k], QD[k], QDD[k]);
      if (FR) add_friction(D->tau, QD[k]);
      m = D->tau;
      break;
    case 5:
      pinocchio::nonLinearEffects(*M, *D, Q[k], QD[k]);
      if (FR) add_friction(D->nle, QD[k]);
      m = D->nle;
      break;
  }
  for (int i = 0; i < m.rows(); ++i)
    for (int j = 0; j < m.cols(); ++j) out[i * m.cols() + j] = m(i, j);
}

int main(int argc, char **argv) {
  if (argc < 4) {
    fprintf(stderr, "usage: %s ROBOT STATES time BATCHES CALLS | run FUNCTION N | values K OUT\n", argv[0]);
    return 2;
  }
  const ModelEntry *entry = nullptr;
  for (const ModelEntry &e : MODELS)
    if (strcmp(e.name, argv[1]) == 0) entry = &e;
  if (!entry) {
    fprintf(stderr, "unknown robot %s\n", argv[1]);
    return 2;
  }
  M = new Model();
  entry->build(*M);
  FR = entry->friction;
  M0 = new Model(*M);
  M0->gravity.setZero();
  D = new Data(*M);
  D0 = new Data(*M0);
  DOF = M->nv;
  double *q, *qd, *qdd;
  const int count = read_states(argv[2], DOF, &q, &qd, &qdd);
  MASK = count - 1;
  for (int k = 0; k < count; ++k) {
    Q.push_back(Eigen::Map<Eigen::VectorXd>(q + k * DOF, DOF));
    QD.push_back(Eigen::Map<Eigen::VectorXd>(qd + k * DOF, DOF));
    QDD.push_back(Eigen::Map<Eigen::VectorXd>(qdd + k * DOF, DOF));
  }
  ZERO = Eigen::VectorXd::Zero(DOF);
  double acc = 0.0;
  if (strcmp(argv[3], "time") == 0 && argc == 6) {
    const int batches = atoi(argv[4]);
    const long calls = atol(argv[5]);
    std::vector<double> t(batches);
    for (int f = 0; f < NFUNC; ++f) {
      acc += run(f, calls, 0);  // warm-up
      for (int b = 0; b < batches; ++b) {
        const double t0 = now_ns();
        acc += run(f, calls, (long)b * calls);
        t[b] = (now_ns() - t0) / (double)calls;
      }
      qsort(t.data(), batches, sizeof(double), cmp_double);
      printf("%s %.3f %.3f\n", FUNC_NAMES[f], t[batches / 2], t[0]);
    }
  } else if (strcmp(argv[3], "run") == 0 && argc == 6) {
    acc = run(func_index(argv[4]), atol(argv[5]), 0);
  } else if (strcmp(argv[3], "values") == 0 && argc == 6) {
    const int n = atoi(argv[4]);
    std::vector<double> out(DOF * DOF);
    FILE *fp = fopen(argv[5], "w");
    for (int f = 0; f < NFUNC; ++f)
      for (int k = 0; k < n; ++k) {
        eval(f, k & MASK, out.data());
        fprintf(fp, "%s %d", FUNC_NAMES[f], k);
        for (int j = 0; j < func_outlen(f, DOF); ++j) fprintf(fp, " %.17g", out[j]);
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

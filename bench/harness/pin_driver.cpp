// Driver for Pinocchio (see common.h for the command line). pin_models.inc (written by
// bench/compare.py from bench/pinocchio_model.py) defines MODELS[]: each robot's Model
// built with the same numeric joint placements and joint-frame inertias as in Python.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>

#include <vector>

#include "common.h"

struct ModelEntry {
  const char *name;
  void (*build)(pinocchio::Model &);
  const double *friction;  // F_v, F_c+, F_c- per joint, or nullptr: dyngen's tau includes it, rnea does not
  bool tip_is_joint;       // the frame "tip" (dyngen's tip frame) coincides with its joint's frame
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
static bool TIP_IS_JOINT;
static pinocchio::JointIndex TJ;  // the tip frame's joint
static pinocchio::FrameIndex TF;  // the tip frame
static Data::Matrix6x JAC;
static Eigen::VectorXd TAU;

// Pinocchio's tip kinematics: of the joint when the tip frame is the joint frame (no frame
// placement to apply), else of the frame "tip" (oMi * placement).
static inline const pinocchio::SE3 &tip_pose() {
  return TIP_IS_JOINT ? D->oMi[TJ] : pinocchio::updateFramePlacement(*M, *D, TF);
}
static inline void tip_jacobian(pinocchio::ReferenceFrame rf) {
  if (TIP_IS_JOINT)
    pinocchio::getJointJacobian(*M, *D, TJ, rf, JAC);
  else
    pinocchio::getFrameJacobian(*M, *D, TF, rf, JAC);
}
static inline pinocchio::Motion tip_classical_acceleration() {
  return TIP_IS_JOINT ? pinocchio::getClassicalAcceleration(*M, *D, TJ, pinocchio::LOCAL_WORLD_ALIGNED)
                      : pinocchio::getFrameClassicalAcceleration(*M, *D, TF, pinocchio::LOCAL_WORLD_ALIGNED);
}

// Fills the strictly lower triangle from the upper one (what Pinocchio leaves to the user).
template <typename Mat>
static inline void symmetrise(Mat &m) {
  m.template triangularView<Eigen::StrictlyLower>() = m.transpose().template triangularView<Eigen::StrictlyLower>();
}

// Friction in the derivatives: d tau_f / d qd = diag(F_v) (the Coulomb term's derivative is 0).
static inline void add_friction_dtau_dqd() {
  for (int j = 0; j < DOF; ++j) D->dtau_dv(j, j) += FR[3 * j];
}

// qdd = aba(q, qd, tau - tau_f(qd)): d qdd / d qd = Pinocchio's ddq_dv - B^-1 diag(F_v).
static inline void aba_derivatives(const Eigen::VectorXd &q, const Eigen::VectorXd &qd, const Eigen::VectorXd &tau) {
  if (!FR) {
    pinocchio::computeABADerivatives(*M, *D, q, qd, tau);
    return;
  }
  TAU = tau;
  for (int j = 0; j < DOF; ++j) {
    const double v = qd[j];
    TAU[j] -= FR[3 * j] * v + (v > 0 ? FR[3 * j + 1] : v < 0 ? -FR[3 * j + 2] : 0.0);
  }
  pinocchio::computeABADerivatives(*M, *D, q, qd, TAU);
  symmetrise(D->Minv);
  for (int j = 0; j < DOF; ++j) D->ddq_dv.col(j) -= FR[3 * j] * D->Minv.col(j);
}

// tau += F_v qd + F_c+ (qd > 0), F_v qd - F_c- (qd < 0), as dyngen's inverse dynamics.
static inline void add_friction(Eigen::VectorXd &tau, const Eigen::VectorXd &qd) {
  for (int j = 0; j < DOF; ++j) {
    const double v = qd[j];
    tau[j] += FR[3 * j] * v + (v > 0 ? FR[3 * j + 1] : v < 0 ? -FR[3 * j + 2] : 0.0);
  }
}

// The control terms: computeAllTerms (M's upper triangle, nle, the joint placements and
// Jacobians, and more: the centre of mass and its Jacobian, the centroidal momentum, the
// energies), joint friction added to nle, the tip Jacobian in base axes into JAC.
static inline void control_terms(const Eigen::VectorXd &q, const Eigen::VectorXd &qd) {
  pinocchio::computeAllTerms(*M, *D, q, qd);
  if (FR) add_friction(D->nle, qd);
  tip_jacobian(pinocchio::LOCAL_WORLD_ALIGNED);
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
    case 6: LOOP(pinocchio::forwardKinematics(*M, *D, Q[k]); const pinocchio::SE3 &T = tip_pose();
                 acc += T.translation()[0] + T.rotation()(2, 2))
    case 7: LOOP(pinocchio::computeJointJacobians(*M, *D, Q[k]); tip_jacobian(pinocchio::LOCAL_WORLD_ALIGNED);
                 acc += JAC(0, 0) + JAC(5, last))
    case 8: LOOP(pinocchio::computeJointJacobians(*M, *D, Q[k]); tip_jacobian(pinocchio::LOCAL);
                 acc += JAC(0, 0) + JAC(5, last))
    case 9: LOOP(pinocchio::forwardKinematics(*M, *D, Q[k], QD[k], ZERO); const pinocchio::Motion a = tip_classical_acceleration();
                 acc += a.linear()[0] + a.angular()[2])
    case 10:
      if (FR) {
        LOOP(pinocchio::computeRNEADerivatives(*M, *D, Q[k], QD[k], QDD[k]); add_friction_dtau_dqd();
             acc += D->dtau_dq(0, 0) + D->dtau_dv(last, last))
      } else {
        LOOP(pinocchio::computeRNEADerivatives(*M, *D, Q[k], QD[k], QDD[k]); acc += D->dtau_dq(0, 0) + D->dtau_dv(last, last))
      }
      break;
    case 11: LOOP(aba_derivatives(Q[k], QD[k], QDD[k]); acc += D->ddq_dq(0, 0) + D->ddq_dv(last, last))
    case 12: LOOP(pinocchio::computeMinverse(*M, *D, Q[k]); symmetrise(D->Minv); acc += D->Minv(0, 0) + D->Minv(last, last))
    case 13:  // one pass for M, nle and the joint Jacobians; M's upper triangle (as crba above)
      LOOP(control_terms(Q[k], QD[k]); const pinocchio::SE3 &T = tip_pose();
           acc += D->M(0, 0) + D->nle[last] + T.translation()[0] + JAC(5, last))
#undef LOOP
  }
  return acc;
}

// Outputs at state k, row-major; the mass matrix with its lower triangle filled from the upper;
// the derivative functions d/dq then d/dqd; forward_dynamics_derivatives with tau = the state's qdd.
static void eval(int f, int k, double *out) {
  Eigen::MatrixXd m;
  const int nn = DOF * DOF;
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
    case 6:
      pinocchio::forwardKinematics(*M, *D, Q[k]);
      m = tip_pose().toHomogeneousMatrix();
      break;
    case 7:
    case 8:
      JAC.setZero();
      pinocchio::computeJointJacobians(*M, *D, Q[k]);
      tip_jacobian(f == 7 ? pinocchio::LOCAL_WORLD_ALIGNED : pinocchio::LOCAL);
      m = JAC;
      break;
    case 9: {
      pinocchio::forwardKinematics(*M, *D, Q[k], QD[k], ZERO);
      m = tip_classical_acceleration().toVector();
      break;
    }
    case 10: {
      pinocchio::computeRNEADerivatives(*M, *D, Q[k], QD[k], QDD[k]);
      if (FR) add_friction_dtau_dqd();
      Eigen::MatrixXd a = D->dtau_dq, b = D->dtau_dv;
      for (int i = 0; i < DOF; ++i)
        for (int j = 0; j < DOF; ++j) out[i * DOF + j] = a(i, j), out[nn + i * DOF + j] = b(i, j);
      return;
    }
    case 11: {
      aba_derivatives(Q[k], QD[k], QDD[k]);
      Eigen::MatrixXd a = D->ddq_dq, b = D->ddq_dv;
      for (int i = 0; i < DOF; ++i)
        for (int j = 0; j < DOF; ++j) out[i * DOF + j] = a(i, j), out[nn + i * DOF + j] = b(i, j);
      return;
    }
    case 12:
      pinocchio::computeMinverse(*M, *D, Q[k]);
      symmetrise(D->Minv);
      m = D->Minv;
      break;
    case 13: {  // B (symmetrised), h, T, J one after the other, each row-major
      JAC.setZero();
      control_terms(Q[k], QD[k]);
      Eigen::MatrixXd b = D->M;
      symmetrise(b);
      const Eigen::Matrix4d t = tip_pose().toHomogeneousMatrix();
      int o = 0;
      for (int i = 0; i < DOF; ++i)
        for (int j = 0; j < DOF; ++j) out[o++] = b(i, j);
      for (int i = 0; i < DOF; ++i) out[o++] = D->nle[i];
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) out[o++] = t(i, j);
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < DOF; ++j) out[o++] = JAC(i, j);
      return;
    }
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
  TIP_IS_JOINT = entry->tip_is_joint;
  TF = M->getFrameId("tip");
  if (TF >= (pinocchio::FrameIndex)M->nframes) {
    fprintf(stderr, "model %s has no frame 'tip'\n", argv[1]);
    return 2;
  }
  TJ = M->frames[TF].parentJoint;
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
  TAU = Eigen::VectorXd::Zero(DOF);
  JAC = Data::Matrix6x::Zero(6, DOF);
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
    std::vector<double> out(2 * DOF * DOF + 7 * DOF + 16);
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

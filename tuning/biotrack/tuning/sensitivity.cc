#include "biotrack/tuning/internal/sensitivity.h"

#include "biotrack/sim/internal/fast_nvector.h"
#include "biotrack/sim/internal/ode_solver.h"
#include "biotrack/sim/internal/time_grid.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <sundials/sundials_context.hpp>

#include "biotrack/config/build.h"
#include "biotrack/core/error.h"
#include "biotrack/sim/closed_loop.h"
#include "biotrack/sim/internal/continuous_driver.h"
#include "biotrack/tuning/internal/dual.h"
#include "biotrack/tuning/internal/gains.h"

namespace biotrack::tuning {

namespace {

using Clock = std::chrono::steady_clock;

// Adams (the default method): the states and their sensitivities are integrated as one ODE of
// 9 (1 + ns) components, z = (x, S e_1, ..., S e_ns), by plain CVODE; one dual-number pass
// gives f and all the columns of (df/dx) S + df/dp at once. The error weights of the
// sensitivity components are zero, so the local error test sees the states alone, with the
// plain simulator's norm; the fixed-point corrector tests the sensitivities' convergence too
// (AugmentedConvTest). This is CVODES's corrector without sensitivity error control, minus its
// per-vector bookkeeping (14 vector operations and 14 interpolations where one does): on the
// paper problem the 13-gain gradient went from 9.5x to 5x a plain evaluation, and to about 3x
// with Dual<N> for ceres::Jet (bench/gradient_options.md).
// BDF keeps CVODES's staggered sensitivities (Newton on the states with the dense solver):
// zero weights would break its difference-quotient Jacobian.
constexpr int kSensMethod = CV_STAGGERED;

// The signals the metrics need, with their parameter derivatives.
// kSigTcl/kSigTcr: the torque law's demand before saturation (the max_torque constraint).
enum Signal : int {
  kSigE1,
  kSigE2,
  kSigE3,
  kSigV,
  kSigW,
  kSigVr,
  kSigWr,
  kSigTl,
  kSigTr,
  kSigTcl,
  kSigTcr,
  kNumSig
};

struct SampleSens {
  double t = 0;
  OutputRow row{};
  double d[kNumSig][kMaxSensitivityParameters] = {};
};

// Forward-mode evaluation of the loop on Dual<N> (tuning/internal/dual.h), N >= the number of
// parameters (the extra components stay zero).
class JetEngine {
 public:
  virtual ~JetEngine() = default;
  virtual void Setup(const LoopModel& model, const ControllerGains<double>& gains,
                     const std::vector<std::vector<int>>& slots) = 0;
  /// ySdot[k] = df/dx yS[k] + df/dp_k. Returns false on a non-finite result.
  virtual bool SensRhs(double t, const double* y, N_Vector* yS, N_Vector* ySdot) = 0;
  /// The augmented system: z = (x, S e_1, ..., S e_ns), zdot = (f, (df/dx) S e_k + df/dp_k).
  virtual bool AugmentedRhs(double t, const double* z, double* zdot) = 0;
  /// S[k] points at the 9 components of S e_k.
  virtual void Outputs(double t, const double* y, const double* const* S, SampleSens* out) = 0;
};

template <int N>
class JetEngineN final : public JetEngine {
 public:
  using J = Dual<N>;
  void Setup(const LoopModel& model, const ControllerGains<double>& gains,
             const std::vector<std::vector<int>>& slots) override {
    model_ = model;
    ns_ = static_cast<int>(slots.size());
    for (int s = 0; s < kNumGainSlots; ++s) GainRef(gains_, s) = J(GainRef(gains, s));
    for (int j = 0; j < ns_; ++j)
      for (int s : slots[static_cast<size_t>(j)]) GainRef(gains_, s).v[j] = 1.0;
  }
  bool SensRhs(double t, const double* y, N_Vector* yS, N_Vector* ySdot) override {
    const double* S[kMaxSensitivityParameters];
    for (int k = 0; k < ns_; ++k) S[k] = N_VGetArrayPointer(yS[k]);
    Load(y, S);
    ContinuousLoopRhs(model_, gains_, t, x_, xdot_, &signals_);
    bool finite = true;
    for (int k = 0; k < ns_; ++k) {
      double* out = N_VGetArrayPointer(ySdot[k]);
      for (int i = 0; i < kLoopStates; ++i) {
        out[i] = xdot_[i].v[k];
        finite = finite && std::isfinite(out[i]);
      }
    }
    return finite;
  }
  bool AugmentedRhs(double t, const double* z, double* zdot) override {
    const double* S[kMaxSensitivityParameters];
    for (int k = 0; k < ns_; ++k) S[k] = z + kLoopStates * (k + 1);
    Load(z, S);
    ContinuousLoopRhs(model_, gains_, t, x_, xdot_, &signals_);
    bool finite = true;
    for (int i = 0; i < kLoopStates; ++i) {
      zdot[i] = xdot_[i].a;
      finite = finite && std::isfinite(zdot[i]);
    }
    for (int k = 0; k < ns_; ++k) {
      double* out = zdot + kLoopStates * (k + 1);
      for (int i = 0; i < kLoopStates; ++i) {
        out[i] = xdot_[i].v[k];
        finite = finite && std::isfinite(out[i]);
      }
    }
    return finite;
  }
  void Outputs(double t, const double* y, const double* const* S, SampleSens* o) override {
    Load(y, S);
    ContinuousLoopRhs(model_, gains_, t, x_, xdot_, &signals_);
    const LoopSignals<J>& s = signals_;
    const J* sig[kNumSig] = {&s.e.e1,       &s.e.e2,         &s.e.e3,         &x_[kStV],
                             &x_[kStOmega], &s.kin.v_r,      &s.kin.omega_r,  &s.tau.left,
                             &s.tau.right,  &s.tau_cmd.left, &s.tau_cmd.right};
    for (int q = 0; q < kNumSig; ++q)
      for (int k = 0; k < ns_; ++k) o->d[q][k] = sig[q]->v[k];
    OutputRow& r = o->row;
    r.fill(0.0);
    r[kColT] = t;
    r[kColX] = y[kStX];
    r[kColY] = y[kStY];
    r[kColTheta] = y[kStTheta];
    r[kColV] = y[kStV];
    r[kColOmega] = y[kStOmega];
    r[kColXd] = s.desired.x;
    r[kColYd] = s.desired.y;
    r[kColThetad] = s.desired.theta;
    r[kColE1] = s.e.e1.a;
    r[kColE2] = s.e.e2.a;
    r[kColE3] = s.e.e3.a;
    r[kColE4] = s.e4.a;
    r[kColE5] = s.e5.a;
    r[kColVr] = s.kin.v_r.a;
    r[kColWr] = s.kin.omega_r.a;
    r[kColTauL] = s.tau.left.a;
    r[kColTauR] = s.tau.right.a;
    r[kColS1] = y[kStS1];
    r[kColS2] = y[kStS2];
    r[kColS4] = y[kStS4];
    r[kColS5] = y[kStS5];
    r[kColTauLCmd] = s.tau_cmd.left.a;
    r[kColTauRCmd] = s.tau_cmd.right.a;
    MarkSaturation(AppliedTorqueLimit(model_), &r);
    o->t = t;
  }

 private:
  void Load(const double* y, const double* const* S) {
    for (int i = 0; i < kLoopStates; ++i) {
      x_[i] = J(y[i]);
      for (int k = 0; k < ns_; ++k) x_[i].v[k] = S[k][i];
    }
  }
  LoopModel model_;
  ControllerGains<J> gains_;
  int ns_ = 0;
  J x_[kLoopStates], xdot_[kLoopStates];
  LoopSignals<J> signals_;
};

std::unique_ptr<JetEngine> MakeJetEngine(int ns) {
  if (ns <= 1) return std::make_unique<JetEngineN<1>>();
  if (ns <= 2) return std::make_unique<JetEngineN<2>>();
  if (ns <= 4) return std::make_unique<JetEngineN<4>>();
  if (ns <= 8) return std::make_unique<JetEngineN<8>>();
  if (ns <= 13) return std::make_unique<JetEngineN<13>>();
  if (ns <= 16) return std::make_unique<JetEngineN<16>>();
  return std::make_unique<JetEngineN<kMaxSensitivityParameters>>();
}

// z = sum_k c[k] X[k] on the augmented vector (CVODE's interpolation at every output time):
// eight elements at a time with their sums in registers, where the generic loop sums over k
// innermost one element at a time (measured: 4.7k -> ~1.5k instructions a call on the paper
// problem's 126 components). Each element is still summed in the order k = 0, 1, ..., and z
// may be one of the X[k] (element i of z reads only element i of the X[k]).
int AugmentedLinearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  constexpr int kBlock = 8;
  const sunindextype n = NV_LENGTH_S(z);
  double* zd = NV_DATA_S(z);
  sunindextype i = 0;
  for (; i + kBlock <= n; i += kBlock) {
    double acc[kBlock] = {};
    for (int k = 0; k < nvec; ++k) {
      const double* x = NV_DATA_S(X[k]) + i;
      for (int e = 0; e < kBlock; ++e) acc[e] += c[k] * x[e];
    }
    for (int e = 0; e < kBlock; ++e) zd[i + e] = acc[e];
  }
  for (; i < n; ++i) {
    double acc = 0;
    for (int k = 0; k < nvec; ++k) acc += c[k] * NV_DATA_S(X[k])[i];
    zd[i] = acc;
  }
  return 0;
}

double Sign(double x) { return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0); }

}  // namespace

struct SensitivitySimulator::Impl {
  // Declared first so it is destroyed last.
  sundials::Context context;
  int ns = -1;
  double rtol = 0, atol = 0;
  bool bdf = false;
  // Adams: y is the augmented z (9 (1 + ns) components) and yS stays empty; BDF: y holds the
  // 9 states and yS the CVODES sensitivities.
  bool augmented = false;
  double weight_scale = 1;  // sqrt(1 + ns): the states' norm over z equals theirs over x
  // The corrector's test on the sensitivities (AugmentedConvTest): their weights
  // 1 / (rtol |S_ik| + atol / pbar_k), CVODES's defaults, and that test's rate estimate.
  std::vector<double> pbar_now, sens_weights;
  double sens_crate = 1, sens_delp = 0;
  SUNNonlinSolConvTestFn cvode_ctest = nullptr;
  void* cvode_ctest_data = nullptr;
  N_Vector y = nullptr;
  N_Vector* yS = nullptr;
  void* cvode = nullptr;
  SUNNonlinearSolver nls = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver ls = nullptr;
  bool initialised = false;
  std::string error;

  LoopModel model;
  ControllerGains<double> gains;
  LoopSignals<double> signals;
  std::unique_ptr<JetEngine> engine;

  ~Impl() { Free(); }
  void Free() {
    if (cvode) CVodeFree(&cvode);
    if (nls) SUNNonlinSolFree(nls);
    if (ls) SUNLinSolFree(ls);
    if (matrix) SUNMatDestroy(matrix);
    if (yS) N_VDestroyVectorArray(yS, std::max(ns, 1));
    if (y) N_VDestroy(y);
    cvode = nullptr;
    nls = nullptr;
    ls = nullptr;
    matrix = nullptr;
    yS = nullptr;
    y = nullptr;
    initialised = false;
  }

  static int AugmentedRhs(sunrealtype t, N_Vector zv, N_Vector zdot, void* data) {
    auto* self = static_cast<Impl*>(data);
    return self->engine->AugmentedRhs(t, N_VGetArrayPointer(zv), N_VGetArrayPointer(zdot)) ? 0 : 1;
  }
  // Error weights of z: the plain simulator's on the states, scaled so that CVODE's WRMS norm
  // over 9 (1 + ns) components equals the states' own over 9; zero on the sensitivities, whose
  // own weights (for AugmentedConvTest) go to sens_weights.
  static int AugmentedWeights(N_Vector zv, N_Vector ewt, void* data) {
    auto* self = static_cast<Impl*>(data);
    const double* z = N_VGetArrayPointer(zv);
    double* w = N_VGetArrayPointer(ewt);
    const sunindextype n = N_VGetLength(zv);
    for (int i = 0; i < kLoopStates; ++i)
      w[i] = self->weight_scale / (self->rtol * std::abs(z[i]) + self->atol);
    for (sunindextype i = kLoopStates; i < n; ++i) w[i] = 0.0;
    double* ws = self->sens_weights.data();
    for (int k = 0; k < self->ns; ++k) {
      const double atol_k = self->atol / self->pbar_now[static_cast<size_t>(k)];
      for (int i = 0; i < kLoopStates; ++i) {
        const int c = kLoopStates * (k + 1) + i;
        ws[c] = 1.0 / (self->rtol * std::abs(z[c]) + atol_k);
      }
    }
    return 0;
  }
  // The fixed-point corrector's convergence test: CVODE's own on the states (the sensitivities'
  // weights in ewt are zero), and then the same rule on the sensitivities with their own
  // weights and rate estimate, as CVODES's sensitivity corrector does. Without it an iteration
  // whose state correction is already small stops while the sensitivities' has not converged:
  // at stiff gains (hgamma |df/dx| near 1) the gradients then came out wrong by orders of
  // magnitude on 13 of 40 random points of the paper problem, with the same cost.
  static int AugmentedConvTest(SUNNonlinearSolver nls, N_Vector ycor, N_Vector del, double tol,
                               N_Vector ewt, void* data) {
    auto* self = static_cast<Impl*>(data);
    const int r = self->cvode_ctest(nls, ycor, del, tol, ewt, self->cvode_ctest_data);
    if (r < 0 || r == SUN_NLS_CONV_RECVR || self->ns <= 0) return r;
    int m = 0;
    SUNNonlinSolGetCurIter(nls, &m);
    const double* d = N_VGetArrayPointer(del);
    const double* ws = self->sens_weights.data();
    const int n = kLoopStates * (1 + self->ns);
    double sum = 0;
    for (int i = kLoopStates; i < n; ++i) sum += (d[i] * ws[i]) * (d[i] * ws[i]);
    const double del_s = std::sqrt(sum / (n - kLoopStates));
    // CVODE's constants: the rate estimate decays by 0.3, divergence is a growth beyond 2x.
    self->sens_crate = m > 0 ? std::max(0.3 * self->sens_crate, del_s / self->sens_delp) : 1.0;
    const double dcon = del_s * std::min(1.0, self->sens_crate) / tol;
    const bool diverging = m >= 1 && del_s > 2.0 * self->sens_delp;
    self->sens_delp = del_s;
    if (dcon <= 1.0) return r;
    return diverging ? SUN_NLS_CONV_RECVR : SUN_NLS_CONTINUE;
  }
  static int Rhs(sunrealtype t, N_Vector yv, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    const double* x = N_VGetArrayPointer(yv);
    double* xd = N_VGetArrayPointer(ydot);
    ContinuousLoopRhs(self->model, self->gains, t, x, xd, &self->signals);
    for (int i = 0; i < kLoopStates; ++i)
      if (!std::isfinite(xd[i])) return 1;
    return 0;
  }
  static int SensRhs(int, sunrealtype t, N_Vector yv, N_Vector, N_Vector* ySv, N_Vector* ySdot,
                     void* data, N_Vector, N_Vector) {
    auto* self = static_cast<Impl*>(data);
    // Nothing here throws (plain arithmetic on dual numbers); a non-finite value asks for a smaller
    // step.
    return self->engine->SensRhs(t, N_VGetArrayPointer(yv), ySv, ySdot) ? 0 : 1;
  }
  static void ErrorHandler(int, const char*, const char* function, char* msg, void* data) {
    static_cast<Impl*>(data)->error = std::string(function) + ": " + msg;
  }
  static void Require(int flag, const char* what) {
    if (flag < 0)
      throw NumericalError(std::string("CVODES (sensitivities): ") + what + " failed (flag " +
                           std::to_string(flag) + ")");
  }

  // (Re)creates the CVODES memory when the problem's size or tolerances change.
  void Prepare(int n_sens, const SimulationConfig& sc) {
    const bool want_bdf = sc.method == SimulationConfig::Method::kBdf;
    if (cvode && n_sens == ns && sc.rtol == rtol && sc.atol == atol && want_bdf == bdf) return;
    Free();
    ns = n_sens;
    rtol = sc.rtol;
    atol = sc.atol;
    bdf = want_bdf;
    augmented = !bdf;
    weight_scale = std::sqrt(1.0 + std::max(ns, 0));
    y = N_VNew_Serial(augmented ? kLoopStates * (1 + std::max(ns, 0)) : kLoopStates, context);
    sens_weights.assign(static_cast<size_t>(kLoopStates * (1 + std::max(ns, 0))), 0.0);
    if (!y) throw NumericalError("CVODES: cannot allocate a vector");
    N_VConst(0.0, y);
    N_VEnableFusedOps_Serial(y, SUNTRUE);  // measured: 13 % faster than unfused here
    InstallFastVectorOps(y);               // and the tight loops of sim/internal/fast_nvector.h
    if (augmented) y->ops->nvlinearcombination = AugmentedLinearCombination;
    if (!augmented) yS = N_VCloneVectorArray(std::max(ns, 1), y);
    cvode = CVodeCreate(bdf ? CV_BDF : CV_ADAMS, context);
    if (!cvode || (!augmented && !yS)) throw NumericalError("CVODES: CVodeCreate failed");
  }

  // y0: the states. The sensitivities start from what y (augmented) or yS holds.
  void Start(double t0, const double* y0, const std::vector<double>& pbar) {
    pbar_now = pbar;
    double* yd = N_VGetArrayPointer(y);
    for (int i = 0; i < kLoopStates; ++i) yd[i] = y0[i];
    if (augmented) {
      if (initialised) {
        Require(CVodeReInit(cvode, t0, y), "CVodeReInit");
        return;
      }
      Require(CVodeInit(cvode, &Impl::AugmentedRhs, t0, y), "CVodeInit");
      Require(CVodeSetUserData(cvode, this), "CVodeSetUserData");
      Require(CVodeSetErrHandlerFn(cvode, &Impl::ErrorHandler, this), "CVodeSetErrHandlerFn");
      Require(CVodeWFtolerances(cvode, &Impl::AugmentedWeights), "CVodeWFtolerances");
      Require(CVodeSetMaxNumSteps(cvode, 100000), "CVodeSetMaxNumSteps");
      nls = SUNNonlinSol_FixedPoint(y, 0, context);
      Require(CVodeSetNonlinearSolver(cvode, nls), "CVodeSetNonlinearSolver");
      const auto* fp = static_cast<SUNNonlinearSolverContent_FixedPoint>(nls->content);
      cvode_ctest = fp->CTest;
      cvode_ctest_data = fp->ctest_data;
      Require(SUNNonlinSolSetConvTestFn(nls, &Impl::AugmentedConvTest, this),
              "SUNNonlinSolSetConvTestFn");
      initialised = true;
      return;
    }
    if (initialised) {
      Require(CVodeReInit(cvode, t0, y), "CVodeReInit");
      if (ns > 0) {
        Require(CVodeSensReInit(cvode, kSensMethod, yS), "CVodeSensReInit");
        // This run's scales: the result must not depend on what ran before on this memory.
        Require(CVodeSetSensParams(cvode, nullptr, const_cast<double*>(pbar.data()), nullptr),
                "CVodeSetSensParams");
      }
      return;
    }
    Require(CVodeInit(cvode, &Impl::Rhs, t0, y), "CVodeInit");
    Require(CVodeSetUserData(cvode, this), "CVodeSetUserData");
    Require(CVodeSetErrHandlerFn(cvode, &Impl::ErrorHandler, this), "CVodeSetErrHandlerFn");
    Require(CVodeSStolerances(cvode, rtol, atol), "CVodeSStolerances");
    Require(CVodeSetMaxNumSteps(cvode, 100000), "CVodeSetMaxNumSteps");
    matrix = SUNDenseMatrix(kLoopStates, kLoopStates, context);
    ls = SUNLinSol_Dense(y, matrix, context);
    Require(CVodeSetLinearSolver(cvode, ls, matrix), "CVodeSetLinearSolver");
    if (ns > 0) {
      Require(CVodeSensInit(cvode, ns, kSensMethod, &Impl::SensRhs, yS), "CVodeSensInit");
      // Sensitivity tolerances scaled by the parameters' magnitudes (CVODES's pbar): an
      // absolute tolerance atol / |p_j| on dx/dp_j.
      Require(CVodeSetSensParams(cvode, nullptr, const_cast<double*>(pbar.data()), nullptr),
              "CVodeSetSensParams");
      Require(CVodeSensEEtolerances(cvode), "CVodeSensEEtolerances");
      // Off: the states' own steps (with it, 2 008 instead of 905 on the paper circle).
      Require(CVodeSetSensErrCon(cvode, SUNFALSE), "CVodeSetSensErrCon");
    }
    initialised = true;
  }

  long Steps() const {
    long v = 0;
    if (initialised) CVodeGetNumSteps(cvode, &v);
    return v;
  }
  long RhsEvals() const {
    long v = 0;
    if (initialised) CVodeGetNumRhsEvals(cvode, &v);
    return v;
  }
};

SensitivitySimulator::SensitivitySimulator() : impl_(std::make_unique<Impl>()) {}
SensitivitySimulator::~SensitivitySimulator() = default;

SensitivityResult SensitivitySimulator::Run(const SimConfig& c,
                                            const std::vector<std::vector<int>>& slots,
                                            const SensitivityOptions& opt) {
  if (c.simulation.mode != SimulationConfig::Mode::kContinuous)
    throw InputError(
        "simulation.mode: gradients need the continuous loop (simulation.mode: continuous), "
        "found sampled");
  const int ns = static_cast<int>(slots.size());
  BIOTRACK_CHECK(ns <= kMaxSensitivityParameters);
  Impl& m = *impl_;
  SensitivityResult res;
  res.num_parameters = ns;
  const size_t nsz = static_cast<size_t>(ns);
  for (auto& v : res.d_ise) v.assign(nsz, 0.0);
  for (auto& v : res.d_iae) v.assign(nsz, 0.0);
  res.d_control_energy.assign(nsz, 0.0);
  res.d_torque_total_variation.assign(nsz, 0.0);
  res.linear.Reset(opt.linear_rho > 0 ? opt.linear_rho : 1.0, ns);
  res.angular.Reset(opt.angular_rho > 0 ? opt.angular_rho : 1.0, ns);
  res.torque.Reset(opt.torque_rho > 0 ? opt.torque_rho : 1.0, ns);

  const std::unique_ptr<Reference> reference =
      BuildReference(c.reference, c.base_dir, c.simulation.duration);
  const Disturbance disturbance = BuildDisturbance(c);
  m.model = {c.robot, StructureFromConfig(c.controller), reference.get(), &disturbance,
             ResolvedPlant(c)};
  m.gains = GainsFromConfig(c.controller);
  if (!m.engine || m.ns != ns) m.engine = MakeJetEngine(ns);
  m.engine->Setup(m.model, m.gains, slots);
  const SimulationConfig& sc = c.simulation;
  m.Prepare(ns, sc);
  std::vector<double> pbar(std::max<size_t>(nsz, 1), 1.0);
  for (int j = 0; j < ns; ++j) {
    const double p = std::abs(GainRef(m.gains, slots[static_cast<size_t>(j)].front()));
    pbar[static_cast<size_t>(j)] = p > 1e-3 ? p : 1.0;
  }
  const std::vector<double> breaks = MergedBreakpoints(*reference, disturbance, sc.duration);
  double y[kLoopStates] = {c.initial_state.x,
                           c.initial_state.y,
                           c.initial_state.theta,
                           c.initial_state.v,
                           c.initial_state.omega,
                           0,
                           0,
                           0,
                           0};
  // S(0) = 0; S[k] points at S e_k wherever the solver keeps it.
  const double* S[kMaxSensitivityParameters];
  if (m.augmented) {
    N_VConst(0.0, m.y);
    for (int k = 0; k < ns; ++k) S[k] = N_VGetArrayPointer(m.y) + kLoopStates * (k + 1);
  } else {
    for (int k = 0; k < std::max(ns, 1); ++k) N_VConst(0.0, m.yS[k]);
    for (int k = 0; k < ns; ++k) S[k] = N_VGetArrayPointer(m.yS[k]);
  }
  MetricsAccumulator metrics;
  SampleSens samples[2];  // the previous and the current output sample, swapped by pointer
  SampleSens* prev_sample = &samples[0];
  SampleSens* cur_sample = &samples[1];
  bool has_prev = false;

  auto record = [&](double t) {
    const SampleSens& prev = *prev_sample;
    SampleSens& cur = *cur_sample;
    m.engine->Outputs(t, y, S, &cur);
    metrics.Add(cur.row);
    const OutputRow& r = cur.row;
    const int cols[kNumSig] = {kColE1, kColE2,   kColE3,   kColV,       kColOmega,  kColVr,
                               kColWr, kColTauL, kColTauR, kColTauLCmd, kColTauRCmd};
    double dz[kMaxSensitivityParameters];
    auto add_peak = [&](SmoothMax* sm, int q) {
      const double z = r[cols[q]], sg = Sign(z);
      for (int j = 0; j < ns; ++j) dz[j] = sg * cur.d[q][j];
      sm->Add(std::abs(z), dz);
    };
    add_peak(&res.linear, kSigVr);
    add_peak(&res.linear, kSigV);
    add_peak(&res.angular, kSigWr);
    add_peak(&res.angular, kSigW);
    add_peak(&res.torque, kSigTcl);
    add_peak(&res.torque, kSigTcr);
    if (has_prev) {
      const OutputRow& p = prev.row;
      const double h = r[kColT] - p[kColT];
      for (int i = 0; i < 3; ++i) {
        const int col = kColE1 + i, q = kSigE1 + i;
        const double ep = p[col], er = r[col];
        const double sp = Sign(ep), sr = Sign(er);
        for (int j = 0; j < ns; ++j) {
          const size_t jj = static_cast<size_t>(j);
          res.d_ise[static_cast<size_t>(i)][jj] += h * (ep * prev.d[q][j] + er * cur.d[q][j]);
          res.d_iae[static_cast<size_t>(i)][jj] += 0.5 * h * (sp * prev.d[q][j] + sr * cur.d[q][j]);
        }
      }
      const double sl = Sign(r[kColTauL] - p[kColTauL]), sr = Sign(r[kColTauR] - p[kColTauR]);
      for (int j = 0; j < ns; ++j) {
        const size_t jj = static_cast<size_t>(j);
        res.d_control_energy[jj] +=
            h * (p[kColTauL] * prev.d[kSigTl][j] + p[kColTauR] * prev.d[kSigTr][j] +
                 r[kColTauL] * cur.d[kSigTl][j] + r[kColTauR] * cur.d[kSigTr][j]);
        res.d_torque_total_variation[jj] += sl * (cur.d[kSigTl][j] - prev.d[kSigTl][j]) +
                                            sr * (cur.d[kSigTr][j] - prev.d[kSigTr][j]);
      }
    }
    std::swap(prev_sample, cur_sample);
    has_prev = true;
    res.end_time = t;
  };

  const auto start = Clock::now();
  m.error.clear();
  // CVODES with its forward sensitivities, as DriveContinuousRun steps it.
  struct Stepper {
    Impl& m;
    double* y;
    int ns;
    const std::vector<double>& pbar;
    long steps0 = 0, rhs0 = 0, steps_total = 0, rhs_total = 0;
    int flag = 0;
    void Bank() {  // CVODES's counters are reset by every ReInit
      steps_total += m.Steps() - steps0;
      rhs_total += m.RhsEvals() - rhs0;
    }
    StepOutcome Advance(double t_out) {
      sunrealtype t_reached = 0;
      flag = CVode(m.cvode, t_out, m.y, &t_reached, CV_NORMAL);
      const double* yd = N_VGetArrayPointer(m.y);
      for (int i = 0; i < kLoopStates; ++i) y[i] = yd[i];
      if (flag >= 0 && ns > 0 && !m.augmented)
        Impl::Require(CVodeGetSens(m.cvode, &t_reached, m.yS), "CVodeGetSens");
      if (flag >= 0) return StepOutcome::kOk;
      const bool by_rhs = flag == CV_RHSFUNC_FAIL || flag == CV_FIRST_RHSFUNC_ERR ||
                          flag == CV_UNREC_RHSFUNC_ERR || flag == CV_SRHSFUNC_FAIL ||
                          flag == CV_FIRST_SRHSFUNC_ERR || flag == CV_UNREC_SRHSFUNC_ERR;
      return by_rhs ? StepOutcome::kStoppedByRhs : StepOutcome::kFailed;
    }
    void Restart(double t0) {
      Bank();
      m.Start(t0, y, pbar);
      steps0 = m.Steps();
      rhs0 = m.RhsEvals();
    }
    void SetStopTime(double t) { Impl::Require(CVodeSetStopTime(m.cvode, t), "CVodeSetStopTime"); }
    double Time() const {
      sunrealtype tcur = 0;
      CVodeGetCurrentTime(m.cvode, &tcur);
      return tcur;
    }
    std::string Error() const {
      return m.error.empty() ? "CVode flag " + std::to_string(flag) : m.error;
    }
    long Steps() const { return steps_total + m.Steps() - steps0; }
    std::string LastSteps() const {
      return DescribeLastSteps(m.cvode, kLoopStateNames, kLoopStates);
    }
    void SetStepLimit(long n) {
      Impl::Require(CVodeSetMaxNumSteps(m.cvode, n), "CVodeSetMaxNumSteps");
    }
  } stepper{m, y, ns, pbar, m.Steps(), m.RhsEvals()};
  DriveContinuousRun(sc, breaks, y, kLoopStates, stepper, record, &res.status, &res.message);
  stepper.Bank();
  res.solver.wall_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  res.solver.steps = stepper.steps_total;
  res.solver.rhs_evaluations = stepper.rhs_total;
  res.metrics = metrics.metrics();
  return res;
}

}  // namespace biotrack::tuning

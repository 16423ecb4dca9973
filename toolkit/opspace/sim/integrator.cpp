#include <opspace/sim/integrator.hpp>
#include <opspace/io/detail/enum_names.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>
#include <arkode/arkode_arkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_proj.h>
#include <ida/ida.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <cmath>
#include <sstream>

namespace opspace {

namespace {
constexpr detail::EnumName<IntegratorKind> kIntegratorNames[] = {
    {IntegratorKind::CvodeAdams, "cvode-adams"}, {IntegratorKind::CvodeBdf, "cvode-bdf"},
    {IntegratorKind::ArkodeErk, "arkode-erk"},   {IntegratorKind::Ida, "ida"},
    {IntegratorKind::SimbodyRkm, "simbody-rkm"}};
}  // namespace

const char* toString(IntegratorKind k) { return detail::nameOf(kIntegratorNames, k); }

IntegratorKind parseIntegratorKind(const std::string& text) { return detail::parseName(kIntegratorNames, text, "integrator"); }

Integrator::~Integrator() = default;

namespace {

// What the SUNDIALS callbacks need: the system, a scratch state carrying the current discrete
// variables (held torques), and counters.
struct OdeContext {
  const SimTK::MultibodySystem* system = nullptr;
  SimTK::State work;
  int nq = 0, nu = 0;
  double projection_accuracy = 1e-10;
  long rhs = 0, projections = 0;
  std::string error;  // the exception text of a failed callback
};

void toState(const sunrealtype* y, double t, OdeContext& c, SimTK::State& s) {
  s.setTime(t);
  SimTK::Vector& q = s.updQ();
  for (int i = 0; i < c.nq; ++i) q[i] = y[i];
  SimTK::Vector& u = s.updU();
  for (int i = 0; i < c.nu; ++i) u[i] = y[c.nq + i];
}

void fromState(const SimTK::State& s, const OdeContext& c, sunrealtype* y) {
  const SimTK::Vector& q = s.getQ();
  for (int i = 0; i < c.nq; ++i) y[i] = q[i];
  const SimTK::Vector& u = s.getU();
  for (int i = 0; i < c.nu; ++i) y[c.nq + i] = u[i];
}

// f(t, y) = [qdot; udot] from Simbody's forward dynamics (constraints included).
bool evaluate(sunrealtype t, const sunrealtype* y, sunrealtype* ydot, OdeContext& c) {
  try {
    toState(y, t, c, c.work);
    c.system->realize(c.work, SimTK::Stage::Acceleration);
    const SimTK::Vector& qd = c.work.getQDot();
    for (int i = 0; i < c.nq; ++i) ydot[i] = qd[i];
    const SimTK::Vector& ud = c.work.getUDot();
    for (int i = 0; i < c.nu; ++i) ydot[c.nq + i] = ud[i];
    ++c.rhs;
    for (int i = 0; i < c.nq + c.nu; ++i)
      if (!std::isfinite(ydot[i])) {
        c.error = "non-finite derivative";
        return false;
      }
    return true;
  } catch (const std::exception& e) {
    c.error = e.what();
    return false;
  }
}

int cvodeRhs(sunrealtype t, N_Vector y, N_Vector ydot, void* ud) {
  return evaluate(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), *static_cast<OdeContext*>(ud)) ? 0 : -1;
}

int idaResidual(sunrealtype t, N_Vector yy, N_Vector yp, N_Vector rr, void* ud) {
  auto& c = *static_cast<OdeContext*>(ud);
  sunrealtype* r = N_VGetArrayPointer(rr);
  if (!evaluate(t, N_VGetArrayPointer(yy), r, c)) return -1;
  const sunrealtype* p = N_VGetArrayPointer(yp);
  for (int i = 0; i < c.nq + c.nu; ++i) r[i] = p[i] - r[i];
  return 0;
}

// Simbody's projections of (q, u) onto the position and velocity constraint manifolds, and of
// the error estimate onto their tangent spaces (when `err` is given).
bool project(sunrealtype t, const sunrealtype* y_in, sunrealtype* y_out, sunrealtype* err, OdeContext& c) {
  try {
    SimTK::State& s = c.work;
    toState(y_in, t, c, s);
    SimTK::ProjectOptions options(c.projection_accuracy);
    SimTK::ProjectResults results;
    SimTK::Vector q_err, u_err;
    if (err) {
      q_err.resize(c.nq);
      u_err.resize(c.nu);
      for (int i = 0; i < c.nq; ++i) q_err[i] = err[i];
      for (int i = 0; i < c.nu; ++i) u_err[i] = err[c.nq + i];
    }
    c.system->realize(s, SimTK::Stage::Position);
    c.system->projectQ(s, q_err, options, results);
    c.system->realize(s, SimTK::Stage::Velocity);
    c.system->projectU(s, u_err, options, results);
    fromState(s, c, y_out);
    if (err) {
      for (int i = 0; i < c.nq; ++i) err[i] = q_err[i];
      for (int i = 0; i < c.nu; ++i) err[c.nq + i] = u_err[i];
    }
    ++c.projections;
    return true;
  } catch (const std::exception& e) {
    c.error = std::string("projection failed: ") + e.what();
    return false;
  }
}

int cvodeProject(sunrealtype t, N_Vector ycur, N_Vector corr, sunrealtype, N_Vector err, void* ud) {
  auto& c = *static_cast<OdeContext*>(ud);
  const sunrealtype* y = N_VGetArrayPointer(ycur);
  sunrealtype* d = N_VGetArrayPointer(corr);
  if (!project(t, y, d, err ? N_VGetArrayPointer(err) : nullptr, c)) return -1;
  for (int i = 0; i < c.nq + c.nu; ++i) d[i] -= y[i];  // the correction, ycur untouched
  return 0;
}

int arkodePostStep(sunrealtype t, N_Vector y, void* ud) {
  auto& c = *static_cast<OdeContext*>(ud);
  sunrealtype* v = N_VGetArrayPointer(y);
  std::vector<sunrealtype> out(c.nq + c.nu);
  if (!project(t, v, out.data(), nullptr, c)) return -1;
  for (int i = 0; i < c.nq + c.nu; ++i) v[i] = out[i];
  return 0;
}

// SUNDIALS reports details through an error handler; keep the text for the exception instead
// of printing it to stderr.
void keepSundialsMessage(int, const char* module, const char* function, char* msg, void* ud) {
  auto& c = *static_cast<OdeContext*>(ud);
  c.error = std::string(module) + "/" + function + ": " + msg;
}

void check(int flag, const char* call) {
  if (flag < 0) throw std::runtime_error(std::string(call) + " failed with flag " + std::to_string(flag));
}

// The SUNDIALS solvers share everything but the memory block and the step call.
class SundialsIntegrator : public Integrator {
 public:
  SundialsIntegrator(const SimTK::MultibodySystem& system, const IntegratorOptions& options)
      : Integrator(options) {
    if (options.rtol <= 0 || options.atol <= 0 || !std::isfinite(options.rtol) || !std::isfinite(options.atol))
      throw BadInput("integrator tolerances must be positive and finite");
    if (options.projection_accuracy <= 0) throw BadInput("projection accuracy must be positive");
    if (options.max_step < 0) throw BadInput("max step must be >= 0");
    ctx_.system = &system;
    ctx_.projection_accuracy = options.projection_accuracy;
    check(SUNContext_Create(nullptr, &sun_), "SUNContext_Create");
  }
  ~SundialsIntegrator() override {
    if (ls_) SUNLinSolFree(ls_);
    if (nls_) SUNNonlinSolFree(nls_);
    if (A_) SUNMatDestroy(A_);
    if (y_) N_VDestroy(y_);
    if (yp_) N_VDestroy(yp_);
    SUNContext_Free(&sun_);
  }

  void initialize(const SimTK::State& state) override {
    if (initialized_) throw std::logic_error("Integrator::initialize called twice; use reinitialize");
    initialized_ = true;
    current_ = state;
    ctx_.nq = current_.getNQ();
    ctx_.nu = current_.getNU();
    const int n = ctx_.nq + ctx_.nu;
    if (!y_) {
      y_ = N_VNew_Serial(n, sun_);
      yp_ = N_VNew_Serial(n, sun_);
    }
    ctx_.work = current_;
    if (projects()) {
      ctx_.system->realize(current_, SimTK::Stage::Velocity);
      ctx_.system->project(current_, options_.projection_accuracy);
    }
    ctx_.work = current_;
    fromState(current_, ctx_, N_VGetArrayPointer(y_));
    create(current_.getTime());
    ctx_.system->realize(current_, SimTK::Stage::Acceleration);
  }

  void reinitialize(const SimTK::State& state) override {
    if (restartResetsStepCount()) steps_base_ += solverSteps();
    ++reinits_;
    current_ = state;
    ctx_.work = current_;
    fromState(current_, ctx_, N_VGetArrayPointer(y_));
    restart(current_.getTime());
    ctx_.system->realize(current_, SimTK::Stage::Acceleration);
  }

  void advanceTo(double t_stop) override {
    if (!initialized_) throw std::logic_error("Integrator::advanceTo before initialize");
    const double t0 = current_.getTime();
    if (t_stop < t0) throw BadInput("advanceTo: t_stop is before the current time");
    if (t_stop == t0) return;
    double t = t0;
    const int flag = step(t_stop, t);
    toState(N_VGetArrayPointer(y_), t, ctx_, current_);
    ctx_.system->realize(current_, SimTK::Stage::Acceleration);
    if (flag < 0) {
      std::ostringstream os;
      os.precision(10);
      os << toString(options_.kind) << " failed at t = " << t << " s (target " << t_stop << " s): " << flagName(flag);
      if (!ctx_.error.empty()) os << " (" << ctx_.error << ")";
      throw IntegrationError(os.str(), t);
    }
  }

  const SimTK::State& state() const override { return current_; }

  IntegratorStats stats() const override {
    IntegratorStats s;
    s.rhs_evaluations = ctx_.rhs;
    s.steps = steps_base_ + solverSteps();
    s.projections = ctx_.projections;
    s.reinitializations = reinits_;
    return s;
  }

 protected:
  virtual bool projects() const = 0;
  virtual void create(double t0) = 0;
  virtual void restart(double t0) = 0;
  /// Whether restart() sets the solver's own step counter back to zero.
  virtual bool restartResetsStepCount() const { return true; }
  virtual int step(double t_stop, double& t) = 0;
  virtual long solverSteps() const = 0;
  virtual std::string flagName(int flag) const = 0;

  SUNContext sun_ = nullptr;
  N_Vector y_ = nullptr, yp_ = nullptr;
  SUNMatrix A_ = nullptr;
  SUNLinearSolver ls_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
  OdeContext ctx_;
  SimTK::State current_;
  long steps_base_ = 0, reinits_ = 0;
  bool initialized_ = false;
};

class CvodeIntegrator final : public SundialsIntegrator {
 public:
  using SundialsIntegrator::SundialsIntegrator;
  ~CvodeIntegrator() override {
    if (mem_) CVodeFree(&mem_);
  }

 protected:
  bool bdf() const { return options_.kind == IntegratorKind::CvodeBdf; }
  bool projects() const override { return bdf() && options_.project; }
  void create(double t0) override {
    mem_ = CVodeCreate(bdf() ? CV_BDF : CV_ADAMS, sun_);
    if (!mem_) throw std::runtime_error("CVodeCreate failed");
    check(CVodeInit(mem_, cvodeRhs, t0, y_), "CVodeInit");
    check(CVodeSetUserData(mem_, &ctx_), "CVodeSetUserData");
    check(CVodeSetErrHandlerFn(mem_, keepSundialsMessage, &ctx_), "CVodeSetErrHandlerFn");
    check(CVodeSStolerances(mem_, options_.rtol, options_.atol), "CVodeSStolerances");
    check(CVodeSetMaxNumSteps(mem_, options_.max_steps), "CVodeSetMaxNumSteps");
    if (options_.max_step > 0) check(CVodeSetMaxStep(mem_, options_.max_step), "CVodeSetMaxStep");
    const int n = ctx_.nq + ctx_.nu;
    if (bdf()) {
      A_ = SUNDenseMatrix(n, n, sun_);
      ls_ = SUNLinSol_Dense(y_, A_, sun_);
      if (!ls_) throw std::runtime_error("SUNLinSol_Dense returned NULL (platform note P2: SUNDIALS linked wrongly)");
      check(CVodeSetLinearSolver(mem_, ls_, A_), "CVodeSetLinearSolver");
      if (options_.project) {
        check(CVodeSetProjFn(mem_, cvodeProject), "CVodeSetProjFn");
        check(CVodeSetEpsProj(mem_, options_.projection_accuracy), "CVodeSetEpsProj");
      }
    } else {
      nls_ = SUNNonlinSol_FixedPoint(y_, 0, sun_);
      check(CVodeSetNonlinearSolver(mem_, nls_), "CVodeSetNonlinearSolver");
    }
  }
  void restart(double t0) override { check(CVodeReInit(mem_, t0, y_), "CVodeReInit"); }
  int step(double t_stop, double& t) override {
    check(CVodeSetStopTime(mem_, t_stop), "CVodeSetStopTime");
    sunrealtype tr = t;
    int flag = CV_SUCCESS;
    while (tr < t_stop) {
      flag = CVode(mem_, t_stop, y_, &tr, CV_NORMAL);
      if (flag < 0) break;
    }
    t = tr;
    return flag;
  }
  long solverSteps() const override {
    long n = 0;
    if (mem_) CVodeGetNumSteps(mem_, &n);
    return n;
  }
  std::string flagName(int flag) const override {
    char* name = CVodeGetReturnFlagName(flag);
    std::string s = name ? name : std::to_string(flag);
    free(name);
    return s;
  }

 private:
  void* mem_ = nullptr;
};

class ArkodeIntegrator final : public SundialsIntegrator {
 public:
  using SundialsIntegrator::SundialsIntegrator;
  ~ArkodeIntegrator() override {
    if (mem_) ARKStepFree(&mem_);
  }

 protected:
  bool projects() const override { return options_.project; }
  void create(double t0) override {
    mem_ = ARKStepCreate(cvodeRhs, nullptr, t0, y_, sun_);
    if (!mem_) throw std::runtime_error("ARKStepCreate failed");
    check(ARKStepSetUserData(mem_, &ctx_), "ARKStepSetUserData");
    check(ARKStepSetErrHandlerFn(mem_, keepSundialsMessage, &ctx_), "ARKStepSetErrHandlerFn");
    check(ARKStepSStolerances(mem_, options_.rtol, options_.atol), "ARKStepSStolerances");
    check(ARKStepSetMaxNumSteps(mem_, options_.max_steps), "ARKStepSetMaxNumSteps");
    if (options_.max_step > 0) check(ARKStepSetMaxStep(mem_, options_.max_step), "ARKStepSetMaxStep");
    if (options_.project) check(ARKStepSetPostprocessStepFn(mem_, arkodePostStep), "ARKStepSetPostprocessStepFn");
  }
  // A one-step method has no history to lose at a tick, so the restart keeps its step size
  // (ARKStepReset; ARKStepReInit would estimate a new one and climb back from it): on the Panda
  // under a 1 kHz servo, 7 RHS evaluations per tick instead of 27, with trajectories equal to
  // 1.4e-12 rad (#21, docs/simulation.md). Reset keeps the step counter running.
  void restart(double t0) override { check(ARKStepReset(mem_, t0, y_), "ARKStepReset"); }
  bool restartResetsStepCount() const override { return false; }
  int step(double t_stop, double& t) override {
    check(ARKStepSetStopTime(mem_, t_stop), "ARKStepSetStopTime");
    sunrealtype tr = t;
    int flag = ARK_SUCCESS;
    while (tr < t_stop) {
      flag = ARKStepEvolve(mem_, t_stop, y_, &tr, ARK_NORMAL);
      if (flag < 0) break;
    }
    t = tr;
    return flag;
  }
  long solverSteps() const override {
    long n = 0;
    if (mem_) ARKStepGetNumSteps(mem_, &n);
    return n;
  }
  std::string flagName(int flag) const override {
    char* name = ARKStepGetReturnFlagName(flag);
    std::string s = name ? name : std::to_string(flag);
    free(name);
    return s;
  }

 private:
  void* mem_ = nullptr;
};

class IdaIntegrator final : public SundialsIntegrator {
 public:
  using SundialsIntegrator::SundialsIntegrator;
  ~IdaIntegrator() override {
    if (mem_) IDAFree(&mem_);
  }

 protected:
  bool projects() const override { return false; }
  void consistentDerivative(double t0) {
    // y'(t0) = f(t0, y0): the ODE form needs no IDACalcIC.
    if (!evaluate(t0, N_VGetArrayPointer(y_), N_VGetArrayPointer(yp_), ctx_))
      throw IntegrationError("ida: the right-hand side failed at t = " + std::to_string(t0) + " (" + ctx_.error + ")", t0);
  }
  void create(double t0) override {
    consistentDerivative(t0);
    mem_ = IDACreate(sun_);
    if (!mem_) throw std::runtime_error("IDACreate failed");
    check(IDAInit(mem_, idaResidual, t0, y_, yp_), "IDAInit");
    check(IDASetUserData(mem_, &ctx_), "IDASetUserData");
    check(IDASetErrHandlerFn(mem_, keepSundialsMessage, &ctx_), "IDASetErrHandlerFn");
    check(IDASStolerances(mem_, options_.rtol, options_.atol), "IDASStolerances");
    check(IDASetMaxNumSteps(mem_, options_.max_steps), "IDASetMaxNumSteps");
    if (options_.max_step > 0) check(IDASetMaxStep(mem_, options_.max_step), "IDASetMaxStep");
    const int n = ctx_.nq + ctx_.nu;
    A_ = SUNDenseMatrix(n, n, sun_);
    ls_ = SUNLinSol_Dense(y_, A_, sun_);
    if (!ls_) throw std::runtime_error("SUNLinSol_Dense returned NULL (platform note P2: SUNDIALS linked wrongly)");
    check(IDASetLinearSolver(mem_, ls_, A_), "IDASetLinearSolver");
  }
  void restart(double t0) override {
    consistentDerivative(t0);
    check(IDAReInit(mem_, t0, y_, yp_), "IDAReInit");
  }
  int step(double t_stop, double& t) override {
    check(IDASetStopTime(mem_, t_stop), "IDASetStopTime");
    sunrealtype tr = t;
    int flag = IDA_SUCCESS;
    while (tr < t_stop) {
      flag = IDASolve(mem_, t_stop, &tr, y_, yp_, IDA_NORMAL);
      if (flag < 0) break;
    }
    t = tr;
    return flag;
  }
  long solverSteps() const override {
    long n = 0;
    if (mem_) IDAGetNumSteps(mem_, &n);
    return n;
  }
  std::string flagName(int flag) const override {
    char* name = IDAGetReturnFlagName(flag);
    std::string s = name ? name : std::to_string(flag);
    free(name);
    return s;
  }

 private:
  void* mem_ = nullptr;
};

// Simbody's own RungeKuttaMerson (it always projects: Simbody's integrators enforce the
// constraints to setConstraintTolerance()).
class SimbodyRkmIntegrator final : public Integrator {
 public:
  SimbodyRkmIntegrator(const SimTK::MultibodySystem& system, const IntegratorOptions& options)
      : Integrator(options), system_(system) {
    if (!options.project) throw BadInput("simbody-rkm always projects; project = false is not available");
    if (options.rtol <= 0) throw BadInput("integrator tolerances must be positive");
  }
  void initialize(const SimTK::State& state) override { start(state); }
  void reinitialize(const SimTK::State& state) override {
    accumulate();
    ++reinits_;
    start(state);
  }
  void advanceTo(double t_stop) override {
    try {
      // The first stepTo() after initialize() may return without advancing: loop.
      while (integ_->getTime() < t_stop) integ_->stepTo(t_stop, t_stop);
    } catch (const std::exception& e) {
      std::ostringstream os;
      os.precision(10);
      os << "simbody-rkm failed at t = " << integ_->getTime() << " s (target " << t_stop << " s): " << e.what();
      throw IntegrationError(os.str(), integ_->getTime());
    }
    system_.realize(integ_->getState(), SimTK::Stage::Acceleration);
  }
  const SimTK::State& state() const override { return integ_->getState(); }
  IntegratorStats stats() const override {
    IntegratorStats s = base_;
    if (integ_) {
      s.rhs_evaluations += integ_->getNumRealizations();
      s.steps += integ_->getNumStepsTaken();
      s.projections += integ_->getNumProjections();
    }
    s.reinitializations = reinits_;
    return s;
  }

 private:
  void accumulate() {
    if (!integ_) return;
    base_.rhs_evaluations += integ_->getNumRealizations();
    base_.steps += integ_->getNumStepsTaken();
    base_.projections += integ_->getNumProjections();
  }
  void start(const SimTK::State& state) {
    integ_ = std::make_unique<SimTK::RungeKuttaMersonIntegrator>(system_);
    integ_->setAccuracy(options_.rtol);
    integ_->setConstraintTolerance(options_.projection_accuracy);
    if (options_.max_step > 0) integ_->setMaximumStepSize(options_.max_step);
    integ_->setInternalStepLimit(static_cast<int>(std::min<long>(options_.max_steps, 1000000000L)));
    integ_->setReturnEveryInternalStep(false);
    integ_->initialize(state);
  }
  const SimTK::MultibodySystem& system_;
  std::unique_ptr<SimTK::RungeKuttaMersonIntegrator> integ_;
  IntegratorStats base_;
  long reinits_ = 0;
};

}  // namespace

std::unique_ptr<Integrator> Integrator::create(const SimTK::MultibodySystem& system, const IntegratorOptions& options) {
  switch (options.kind) {
    case IntegratorKind::CvodeAdams:
    case IntegratorKind::CvodeBdf: return std::make_unique<CvodeIntegrator>(system, options);
    case IntegratorKind::ArkodeErk: return std::make_unique<ArkodeIntegrator>(system, options);
    case IntegratorKind::Ida: return std::make_unique<IdaIntegrator>(system, options);
    case IntegratorKind::SimbodyRkm: return std::make_unique<SimbodyRkmIntegrator>(system, options);
  }
  throw BadInput("unknown integrator kind");
}

}  // namespace opspace

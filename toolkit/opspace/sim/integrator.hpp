#pragma once
// Time integration of a Simbody system's equations of motion by SUNDIALS (or, for comparison,
// by Simbody's own Runge-Kutta-Merson). The state vector is y = [q; u] of the Simbody State
// (all of its q and u, mimic and loop-closure coordinates included); the right-hand side sets
// them, realizes Stage::Acceleration and returns [qdot; udot]. Acceleration-level
// constraints are satisfied by Simbody at every evaluation; position and velocity constraints
// drift unless projected:
//   cvode-adams  CVODE Adams-Moulton, fixed-point iteration, no projection (free motion)
//   cvode-bdf    CVODE BDF, Newton with a dense linear solver, projection through
//                CVodeSetProjFn calling Simbody's projectQ / projectU (error estimate included)
//   arkode-erk   ARKODE explicit Runge-Kutta, post-step projection (ARKStepSetPostprocessStepFn)
//   ida          IDA on the ODE form F(t, y, y') = y' - f(t, y), dense Newton, no projection
//   simbody-rkm  SimTK::RungeKuttaMersonIntegrator, Simbody's own projection
// Discrete state (the held controller torques) may change only between advanceTo() calls;
// call reinitialize() after such a change so that multistep methods restart there.

#include <Eigen/Core>
#include <memory>
#include <stdexcept>
#include <string>

namespace SimTK {
class MultibodySystem;
class State;
}  // namespace SimTK

namespace opspace {

enum class IntegratorKind { CvodeAdams, CvodeBdf, ArkodeErk, Ida, SimbodyRkm };
const char* toString(IntegratorKind k);
/// "cvode-adams", "cvode-bdf", "arkode-erk", "ida", "simbody-rkm"; throws std::invalid_argument.
IntegratorKind parseIntegratorKind(const std::string& text);

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::CvodeBdf;
  double rtol = 1e-8;
  double atol = 1e-10;
  /// Position/velocity constraint accuracy of the projections (Simbody's weighted RMS norm).
  double projection_accuracy = 1e-10;
  /// Project onto the constraint manifold (cvode-bdf, arkode-erk, simbody-rkm). Off: let the
  /// constraint error drift, to show what projection buys.
  bool project = true;
  double max_step = 0.0;       ///< 0: no limit
  long max_steps = 100000;     ///< per advanceTo() call
};

/// A SUNDIALS (or Simbody) failure: names the solver, the time reached and the flag.
class IntegrationError : public std::runtime_error {
 public:
  IntegrationError(const std::string& what, double time) : std::runtime_error(what), time_(time) {}
  double time() const { return time_; }

 private:
  double time_;
};

struct IntegratorStats {
  long rhs_evaluations = 0;   ///< right-hand-side (or residual) evaluations, all of them
  long steps = 0;
  long projections = 0;
  long reinitializations = 0;
};

class Integrator {
 public:
  static std::unique_ptr<Integrator> create(const SimTK::MultibodySystem& system, const IntegratorOptions& options);
  virtual ~Integrator();

  /// Starts at `state` (realized or not); projects it first when projection is on.
  virtual void initialize(const SimTK::State& state) = 0;
  /// Integrates to exactly t_stop (never past it) and leaves the result in state(), realized
  /// to Stage::Acceleration. Throws IntegrationError; state() then holds the last good point.
  virtual void advanceTo(double t_stop) = 0;
  /// Restarts from `state` (same time) after a discrete change, e.g. new held torques.
  virtual void reinitialize(const SimTK::State& state) = 0;
  virtual const SimTK::State& state() const = 0;
  virtual IntegratorStats stats() const = 0;
  const IntegratorOptions& options() const { return options_; }

 protected:
  explicit Integrator(const IntegratorOptions& options) : options_(options) {}
  IntegratorOptions options_;
};

}  // namespace opspace

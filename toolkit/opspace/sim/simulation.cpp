#include <opspace/sim/simulation.hpp>

#include <opspace/control/augmented_object_controller.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace opspace {

double positionConstraintError(const SimTK::State& state) {
  const SimTK::Vector& e = state.getQErr();
  double m = 0;
  for (int i = 0; i < e.size(); ++i) m = std::max(m, std::abs(e[i]));
  return m;
}

double velocityConstraintError(const SimTK::State& state) {
  const SimTK::Vector& e = state.getUErr();
  double m = 0;
  for (int i = 0; i < e.size(); ++i) m = std::max(m, std::abs(e[i]));
  return m;
}

Simulation::~Simulation() = default;

Simulation::Simulation(const RobotModel& model, const Eigen::VectorXd& q0, const Eigen::VectorXd& qdot0,
                       const SimulationOptions& options)
    : model_(model), options_(options) {
  if (!(options.duration > 0) || !std::isfinite(options.duration))
    throw BadInput("simulation duration must be positive, got " + std::to_string(options.duration));
  if (!(options.output_period >= 0) || !std::isfinite(options.output_period))
    throw BadInput("output period must be >= 0, got " + std::to_string(options.output_period));
  initial_ = std::make_unique<SimTK::State>(model.defaultState());
  model.setState(*initial_, q0, qdot0);
  const auto& system = model.system();
  system.realize(*initial_, SimTK::Stage::Velocity);
  if (positionConstraintError(*initial_) > options.assembly_accuracy ||
      velocityConstraintError(*initial_) > options.assembly_accuracy) {
    // A closed chain from a rough guess: move the free q's onto the constraint manifold
    // (Simbody's Assembler), then project the speeds.
    SimTK::Assembler assembler(system);
    assembler.setAccuracy(options.assembly_accuracy);
    assembler.assemble(*initial_);
    system.realize(*initial_, SimTK::Stage::Velocity);
    system.projectU(*initial_, options.assembly_accuracy);
  }
  system.realize(*initial_, SimTK::Stage::Acceleration);
}

const SimTK::State& Simulation::initialState() const { return *initial_; }

SimulationResult Simulation::run() {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto& system = model_.system();
  SimulationResult result;
  SimTK::State s = *initial_;
  const double T = options_.duration;
  const double servo_T = controller_ ? controller_->servoPeriod() : 0.0;
  const double param_T = controller_ ? controller_->parameterPeriod() : 0.0;
  const double out_T = options_.output_period;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  long k_servo = 0, k_param = 0, k_out = 0;
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(model_.nv()), wrench;

  // The joints' limits, per independent coordinate (1-dof joints only), and the open intervals.
  struct Watched {
    std::string name;
    int q = -1, u = -1;
    double effort = 0, lower = 0, upper = 0;
    int open_effort = -1, open_limit = -1;  // index into result.limits.events
  };
  std::vector<Watched> watched;
  for (const auto& j : model_.joints()) {
    if (j.mimic_of || j.nq != 1 || j.nu != 1) continue;
    const bool has_effort = std::isfinite(j.effort) && j.effort > 0;
    if (!has_effort && !std::isfinite(j.lower) && !std::isfinite(j.upper)) continue;
    watched.push_back({model_.coordinateNames()[static_cast<size_t>(j.q_index)], j.q_index, j.u_index,
                       has_effort ? j.effort : 0.0, j.lower, j.upper});
  }
  LimitReport& limits = result.limits;
  auto open = [&](int& slot, const char* kind, const std::string& joint, double t, double peak) {
    if (slot >= 0) {
      limits.events[static_cast<size_t>(slot)].t_end = t;
      limits.events[static_cast<size_t>(slot)].peak = std::max(limits.events[static_cast<size_t>(slot)].peak, peak);
      return;
    }
    if (limits.events.size() >= 1000) {
      ++limits.events_dropped;
      return;
    }
    slot = static_cast<int>(limits.events.size());
    limits.events.push_back({kind, joint, t, t, peak});
  };
  // At a servo tick: clamp the commanded torques (when asked) and note what went past a limit.
  auto watch = [&](double t, const Eigen::VectorXd& q) {
    bool saturated = false, past = false;
    for (auto& w : watched) {
      if (w.effort > 0) {
        const double ratio = std::abs(tau(w.u)) / w.effort;
        limits.peak_effort_ratio = std::max(limits.peak_effort_ratio, ratio);
        if (ratio > 1.0) {
          saturated = true;
          open(w.open_effort, "effort", w.name, t, ratio);
          if (options_.effort_limits) tau(w.u) = std::copysign(w.effort, tau(w.u));
        } else {
          w.open_effort = -1;
        }
      }
      const double beyond = std::max({0.0, w.lower - q(w.q), q(w.q) - w.upper});
      limits.peak_past_limit = std::max(limits.peak_past_limit, beyond);
      if (beyond > 0) {
        past = true;
        open(w.open_limit, "limit", w.name, t, beyond);
      } else {
        w.open_limit = -1;
      }
    }
    limits.saturated_ticks += saturated;
    limits.past_limit_ticks += past;
  };

  auto tick = [&](SimTK::State& st, bool parameters, bool servo) {
    system.realize(st, SimTK::Stage::Acceleration);
    // The controller sees what a robot gives: t, q, qdot and the sensors' reading.
    ControllerContext ctx{model_, st.getTime(), model_.q(st), model_.qdot(st), wrench};
    // A controller that meets a singularity it cannot handle (opspace::Singular, e.g. an exact
    // inverse at rank deficiency) fails like one returning a non-finite torque: the run ends
    // there and keeps its partial trajectory.
    auto guarded = [&](const char* layer, const auto& call) {
      try {
        call();
      } catch (const Singular& e) {
        throw ControllerError("controller '" + controller_->name() + "' (" + layer + ") at t = " +
                              std::to_string(st.getTime()) + ": " + e.what());
      }
    };
    if (parameters) {
      guarded("parameter layer", [&] { controller_->updateParameters(ctx); });
      ++result.parameter_ticks;
    }
    if (servo) {
      if (sensor_) ctx.wrench = wrench = sensor_(st);
      guarded("servo", [&] { controller_->servo(ctx, tau); });
      if (tau.size() != model_.nv() || !tau.allFinite())
        throw ControllerError("controller '" + controller_->name() + "' returned " +
                                 (tau.allFinite() ? "a wrong-size" : "a non-finite") + " torque at t = " +
                                 std::to_string(st.getTime()));
      watch(st.getTime(), ctx.q);
      model_.setJointForces(st, tau);
      ++result.servo_ticks;
    }
  };
  auto record = [&](const SimTK::State& st) {
    if (!recorder_) return;
    recorder_(Sample{st.getTime(), st, tau, wrench});
    ++result.samples;
  };

  std::unique_ptr<Integrator> integ = Integrator::create(system, options_.integrator);
  if (controller_) tick(s, param_T > 0, true);
  if (sensor_ && !controller_) wrench = sensor_(s);
  integ->initialize(s);
  record(integ->state());
  if (progress_) progress_(0.0, T);

  try {
    while (true) {
      const double next_servo = controller_ ? (k_servo + 1) * servo_T : kInf;
      const double next_param = param_T > 0 ? (k_param + 1) * param_T : kInf;
      const double next_out = out_T > 0 ? (k_out + 1) * out_T : kInf;
      const double t_next = std::min({next_servo, next_param, next_out, T});
      const double same = 1e-12 * std::max(1.0, t_next);
      integ->advanceTo(t_next);
      const bool is_servo = std::abs(next_servo - t_next) <= same;
      const bool is_param = std::abs(next_param - t_next) <= same;
      const bool is_out = std::abs(next_out - t_next) <= same;
      const bool is_end = std::abs(T - t_next) <= same;
      k_servo += is_servo;
      k_param += is_param;
      k_out += is_out;
      if ((is_servo || is_param) && !is_end) {
        SimTK::State st = integ->state();
        tick(st, is_param, is_servo);
        if (is_servo) integ->reinitialize(st);
      } else if (sensor_ && is_servo) {
        wrench = sensor_(integ->state());
      }
      if (is_out || is_end) {
        record(integ->state());
        if (progress_) progress_(t_next, T);
      }
      if (is_end) break;
    }
    result.completed = true;
  } catch (const IntegrationError& e) {
    result.message = e.what();
    record(integ->state());  // the last good point, so that the partial trajectory ends there
  } catch (const ControllerError& e) {
    result.message = e.what();
    record(integ->state());
  }
  result.t_end = integ->state().getTime();
  result.stats = integ->stats();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

std::function<Eigen::VectorXd(const SimTK::State&)> graspWrenchSensor(std::shared_ptr<const AugmentedObjectController> controller,
                                                                       const RobotModel& model) {
  if (!controller) throw BadInput("graspWrenchSensor: no controller");
  return [controller, &model](const SimTK::State& s) { return controller->measuredGraspWrenchVector(model, s); };
}

}  // namespace opspace

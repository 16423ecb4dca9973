#include <algorithm>
#include <sstream>
#include <opspace/studies/scenario_simulation.hpp>

#include <Simbody.h>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <tuple>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <opspace/control/augmented_object_controller.hpp>
#include <opspace/dynamics/augmented_object_model.hpp>
#include <opspace/dynamics/inverse_kinematics.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/io/progress.hpp>
#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/sim/trajectory_recorder.hpp>
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/detail/work_bounds.hpp>
#include <opspace/studies/usage_error.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_singularities.hpp>

namespace opspace::studies {
namespace {

namespace fs = std::filesystem;

nlohmann::json integratorJson(const IntegratorOptions& o) {
  return {{"type", toString(o.kind)},       {"rtol", o.rtol},         {"atol", o.atol},
          {"projection_accuracy", o.projection_accuracy}, {"project", o.project},
          {"max_step", o.max_step},         {"max_steps", o.max_steps}};
}

}  // namespace

void applyOverrides(Scenario& sc, const ScenarioOverrides& a) {
  if (a.integrator) {
    try {
      sc.integrator.kind = parseIntegratorKind(*a.integrator);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--integrator: ") + e.what());
    }
    if (sc.integrator.kind == IntegratorKind::SimbodyRkm) sc.integrator.project = true;
  }
  if (a.duration) {
    if (!(*a.duration > 0) || !std::isfinite(*a.duration))
      throw UsageError("--duration must be positive, got " + std::to_string(*a.duration));
    sc.duration = *a.duration;
  }
  if (a.estimate_mass_scale) {
    if (!sc.osc && !sc.augmented)
      throw UsageError("--estimate-mass-scale: the scenario's controller is not operational-space or augmented-object");
    if (!(*a.estimate_mass_scale > 0) || !std::isfinite(*a.estimate_mass_scale))
      throw UsageError("--estimate-mass-scale must be positive, got " + std::to_string(*a.estimate_mass_scale));
    if (sc.osc) sc.osc->estimate.scale = *a.estimate_mass_scale;
    if (sc.augmented) sc.augmented->estimate_mass_scale = *a.estimate_mass_scale;
  }
  if (a.tension_ki) {
    if (!sc.augmented) throw UsageError("--tension-ki: the scenario's controller is not augmented-object");
    if (!(*a.tension_ki >= 0) || !std::isfinite(*a.tension_ki)) throw UsageError("--tension-ki must be finite and >= 0, got " + std::to_string(*a.tension_ki));
    sc.augmented->gains.tension_ki = *a.tension_ki;
  }
  if (a.split) {
    if (!sc.augmented) throw UsageError("--split: the scenario's controller is not augmented-object");
    try {
      sc.augmented->gains.split = parseForceSplit(*a.split);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--split: ") + e.what());
    }
  }
  if (a.decoupling) {
    if (!sc.osc) throw UsageError("--decoupling: the scenario's controller is not operational-space");
    if (*a.decoupling != "full" && *a.decoupling != "none")
      throw UsageError("--decoupling: expected full or none, got '" + *a.decoupling + "'");
    sc.osc->gains.decoupled = *a.decoupling == "full";
  }
  if (a.velocity_terms) {
    if (!sc.osc) throw UsageError("--velocity-terms: the scenario's controller is not operational-space");
    if (*a.velocity_terms != "factored" && *a.velocity_terms != "held")
      throw UsageError("--velocity-terms: expected factored or held, got '" + *a.velocity_terms + "'");
    sc.osc->gains.factor_velocity_terms = *a.velocity_terms == "factored";
  }
  if (a.parameter_rate) {
    // The controllers with a slow layer, as the scenario file's parameter_rate key allows it.
    if (!sc.osc && sc.controller != "joint-pd")
      throw UsageError("--parameter-rate: the scenario's controller (" + sc.controller +
                       ") has no parameter layer (operational-space and joint-pd have)");
    if (!(*a.parameter_rate >= 0) || !std::isfinite(*a.parameter_rate))
      throw UsageError("--parameter-rate must be finite and >= 0 (0: single rate), got " + std::to_string(*a.parameter_rate));
    sc.parameter_rate = *a.parameter_rate;
  }
  for (const auto& [flag, given, field] : {std::tuple{"--k-dextrous", a.k_dextrous, &DextrousGains::k_dextrous},
                                           std::tuple{"--k-limit", a.k_limit, &DextrousGains::k_limit}}) {
    if (!given) continue;
    const double value = *given;
    if (!sc.dextrous) throw UsageError(std::string(flag) + ": the scenario's controller is not dextrous");
    if (!(value >= 0) || !std::isfinite(value)) throw UsageError(std::string(flag) + " must be finite and >= 0");
    sc.dextrous->gains.*field = value;
  }
  if (a.strategy) {
    if (!sc.singularity) throw UsageError("--strategy: the scenario's controller is not singularity");
    try {
      sc.singularity->options.strategy = parseSingularityStrategy(*a.strategy);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--strategy: ") + e.what());
    }
  }
  if (a.null_space) {
    if (!sc.osc) throw UsageError("--null-space: the scenario's controller is not operational-space");
    try {
      sc.osc->null_space = NullSpaceInverse::parse(*a.null_space);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--null-space: ") + e.what());
    }
  }

}

ScenarioSimulation::ScenarioSimulation(Scenario scenario) : sc_(std::move(scenario)) {
  Scenario& sc = sc_;
  ModelOptions options;
  options.gravity = sc.gravity;
  options.joint_stops = sc.stops;
  std::string urdf_xml, label = sc.robot;
  Eigen::VectorXd q0;
  if (sc.dual_arm) {
    DualArmSystem sys;
    try {
      sys = makeDualArm(sc.dual);
    } catch (const std::invalid_argument& e) {
      throw UsageError(sc.where("robot.q_arm") + ": [robot] " + e.what());
    }
    urdf_xml = sys.urdf_xml;
    options.loop_welds = sys.options.loop_welds;
    q0 = sys.q0;
    label = "dual-arm(" + sc.robot + ")";
  } else if (sc.macro_mini) {
    urdf_xml = composeMacroMini(sc.macro_mini->spec).urdf_xml;
    label = "macro-mini(" + sc.macro_mini->name + ")";
  } else if (sc.multi_arm) {
    const MultiArmSystem sys = composeMultiArm(sc.multi_arm->spec);
    urdf_xml = sys.urdf_xml;
    options.loop_welds = sys.options.loop_welds;
    label = "multi-arm(" + sc.multi_arm->name + ")";
  } else {
    std::ifstream in(sc.robot);
    urdf_xml.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::shared_ptr<ContactModel> contact;
  if (!sc.surfaces.empty()) {
    try {
      contact = ContactModel::create(sc.surfaces, sc.contacts);
    } catch (const std::invalid_argument& e) {
      throw UsageError(sc.path + ": [environment] " + e.what());
    }
    options.extensions.push_back(contact->extension());
  }
  std::unique_ptr<RobotModel> model;
  try {
    model = std::make_unique<RobotModel>(RobotModel::fromUrdfString(urdf_xml, sc.dual_arm || sc.macro_mini || sc.multi_arm ? label : sc.robot, options));
  } catch (const std::invalid_argument& e) {  // an unknown contact link; else the model's own error (it names the file)
    for (const auto& cp : sc.contacts)
      if (!cp.link.empty() && std::string(e.what()).find("'" + cp.link + "'") != std::string::npos)
        throw UsageError(sc.where("contact." + cp.link) + ": [[environment.contact]] " + e.what());
    throw UsageError(sc.path + ": [robot] " + e.what());
  }
  if (sc.multi_arm) {  // assembled at the shipped object pose (Simbody's Assembler)
    const ShippedMultiArm& shipped = *sc.multi_arm;
    try {
      q0 = assembleMultiArm(*model, composeMultiArm(shipped.spec), shipped.spec, shipped.R_WO, shipped.p_WO);
    } catch (const std::runtime_error& e) {
      throw UsageError(sc.path + ": [robot] system: " + e.what());
    }
  }
  if (sc.q0) q0 = *sc.q0;
  if (q0.size() != model->nq())
    throw UsageError(sc.where("robot.q0") + ": [robot] q0: has " + std::to_string(q0.size()) + " values; " +
                     model->name() + " has " + std::to_string(model->nq()) + " coordinates");
  const Eigen::VectorXd qdot0 = sc.qdot0 ? *sc.qdot0 : Eigen::VectorXd::Zero(model->nv());
  if (qdot0.size() != model->nv())
    throw UsageError(sc.where("robot.qdot0") + ": [robot] qdot0: has " + std::to_string(qdot0.size()) + " values; " +
                     model->name() + " has " + std::to_string(model->nv()) + " speeds");
  if (sc.record_point && !model->hasLink(sc.record_point->link))
    throw UsageError(sc.where("run.record_link") + ": [run] record_link: unknown link '" + sc.record_point->link + "'");


  // The controller.
  std::shared_ptr<Controller> controller;
  std::shared_ptr<const AugmentedObjectController> grasp_sensor;  ///< its sensor in simulation
  if (sc.controller == "joint-pd") {
    const auto joints = JointPdController::actuatedJoints(*model);
    const auto na = static_cast<Eigen::Index>(joints.size());
    auto sized = [&](const Eigen::VectorXd& v, const char* key) {
      if (v.size() == 1) return Eigen::VectorXd(Eigen::VectorXd::Constant(na, v(0)));
      if (v.size() != na)
        throw UsageError(sc.where(std::string("controller.") + key) + ": [controller] " + key + ": has " +
                         std::to_string(v.size()) + " values; expected 1 or " + std::to_string(na) +
                         " (one per actuated joint)");
      return v;
    };
    Eigen::VectorXd qd(na);
    for (Eigen::Index i = 0; i < na; ++i) qd(i) = q0(joints[static_cast<size_t>(i)].first);
    if (sc.q_desired) qd = sized(*sc.q_desired, "q_desired");
    controller = std::make_shared<JointPdController>(*model, qd, sized(sc.kp, "kp"), sized(sc.kd, "kd"),
                                                     sc.gravity_compensation);
  } else if (sc.controller == "operational-space") {
    const OscScenario& o = *sc.osc;
    OperationalPoint point;
    point.link = o.tip;
    point.p_L = o.point;
    if (!model->hasLink(o.tip))
      throw UsageError(sc.where("controller.tip") + ": [controller] tip: unknown link '" + o.tip + "'");
    SimTK::State s0 = model->defaultState();
    model->setState(s0, q0, qdot0);
    TaskKinematics tk;
    computeTaskKinematics(*model, s0, point, tk);
    const Eigen::Matrix3d R0 = o.rpy ? rotationFromRpy(*o.rpy) : tk.R_BL;
    TaskTrajectory trajectory;
    if (o.trajectory == "hold") {
      trajectory = holdTrajectory(o.position.value_or(tk.p_BP), R0);
    } else {
      trajectory = o.circle.from(tk.p_BP, R0, o.center);
    }
    auto osc = std::make_shared<OperationalSpaceController>(point, trajectory, o.gains,
                                                            GeneralizedSelection::parse(o.force_axes, rotationFromRpy(o.force_frame_rpy)),
                                                            o.desired_force, o.null_space);
    if (o.force_step) {
      const Eigen::Matrix<double, 6, 1> before = o.desired_force, after = *o.force_step;
      const double t_step = o.force_step_time;
      osc->setForceProfile([before, after, t_step](double t) { return t < t_step ? before : after; });
    }
    if (o.posture) {
      if (o.posture->size() != model->nq())
        throw UsageError(sc.where("controller.posture") + ": [controller] posture: has " +
                         std::to_string(o.posture->size()) + " values; expected " + std::to_string(model->nq()));
      osc->setPosture(*o.posture);
    }
    if (!o.estimate.isIdentity()) {
      if (sc.dual_arm) throw UsageError(sc.where("controller.estimate") + ": [controller] estimate_*: not available for a dual-arm system");
      try {
        // The robot without the simulation's contact elements, its masses edited in memory.
        ModelOptions est_options;
        est_options.gravity = sc.gravity;
        osc->setEstimateModel(std::make_shared<RobotModel>(
            RobotModel::fromUrdfString(urdf_xml, sc.robot, est_options).withInertialEdit(o.estimate)));
      } catch (const std::invalid_argument& e) {
        throw UsageError(sc.where("controller.estimate") + ": [controller] estimate_*: " + e.what());
      }
    }
    controller = osc;
  } else if (sc.controller == "singularity") {
    SingularityScenario& g = *sc.singularity;
    OperationalPoint point;
    point.link = g.tip;
    point.p_L = g.point;
    point.task = TaskSelection::parse(g.task);
    if (!model->hasLink(g.tip))
      throw UsageError(sc.where("controller.tip") + ": [controller] tip: unknown link '" + g.tip + "'");
    // The closed-form factors are the robot's, found by its structure (not by the file name);
    // the numeric factor sigma_min is there for any robot.
    try {
      // A closed-form factor by name: that model alone, so that the controller says so when it
      // belongs to another task; any other name: every factor of this task (sigma_min included).
      const auto closed = findAnalyticSingularities(*model);
      const std::vector<std::string> closed_names = closed ? closed->factorNames() : std::vector<std::string>{};
      if (std::find(closed_names.begin(), closed_names.end(), g.options.factor) != closed_names.end())
        g.options.singularities = closed;
      else
        g.options.singularities = findSingularities(*model, point);
    } catch (const Unsupported& e) {
      throw Unsupported(sc.where("controller.factor") + ": [controller] factor '" + g.options.factor + "': " + e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(sc.where("controller.tip") + ": [controller] singularity factors for '" + g.tip + "': " + e.what());
    }
    auto checkSize = [&](const Eigen::VectorXd& v, const std::string& key) {
      if (v.size() != model->nq())
        throw UsageError(sc.where("controller." + key) + ": [controller] " + key + ": has " + std::to_string(v.size()) +
                         " values; " + model->name() + " has " + std::to_string(model->nq()) + " coordinates");
    };
    checkSize(g.end_q, "line.end_q");
    auto poseAt = [&](const Eigen::VectorXd& q) {
      SimTK::State st = model->defaultState();
      model->setState(st, q, Eigen::VectorXd::Zero(model->nv()));
      TaskKinematics tk;
      computeTaskKinematics(*model, st, point, tk);
      return std::pair{tk.p_BP, tk.R_BL};
    };
    const auto [p1, R1] = poseAt(g.end_q);
    if (g.through_q) {
      checkSize(*g.through_q, "line.through_q");
      const auto [pm, Rm] = poseAt(*g.through_q);
      try {
        // Full pose for a 6-D task; the position rows only otherwise (a 3-D task's IK ignores R).
        q0 = solveInverseKinematics(*model, point, 2 * pm - p1, Rm * R1.transpose() * Rm, q0).q;
      } catch (const std::runtime_error& e) {
        throw UsageError(sc.where("controller.line.through_q") + ": [controller.line] through_q: the line's start: " +
                         e.what() + " (q0 is the guess)");
      }
    }
    const auto [p0, R0] = poseAt(q0);
    std::shared_ptr<SingularityController> ctrl;
    try {
      ctrl = std::make_shared<SingularityController>(
          point, lineTrajectory(p0, R0, p1, R1, g.start_time, g.move_duration, g.back_and_forth, g.dwell), g.options);
    } catch (const std::invalid_argument& e) {
      throw UsageError(sc.where("controller.factor") + ": [controller] " + e.what());
    }
    if (g.posture) {
      checkSize(*g.posture, "posture");
      ctrl->setPosture(*g.posture);
    }
    controller = ctrl;
  } else if (sc.controller == "augmented-object") {
    const ShippedMultiArm& shipped = *sc.multi_arm;
    const MultiArmSystem sys = composeMultiArm(shipped.spec);
    AugmentedScenario aug = *sc.augmented;
    if (aug.squeeze != 0) aug.gains.squeeze = {SqueezePair{0, 1, aug.squeeze}};
    SimTK::State s0 = model->defaultState();
    model->setState(s0, q0, qdot0);
    const AugmentedObjectModel m0 = computeAugmentedObjectModel(*model, s0, shipped.spec, sys, shipped.task);
    const TaskTrajectory trajectory = aug.circle.radius > 0 || aug.circle.amplitude != 0
                                          ? aug.circle.from(m0.p_P, m0.R_O)
                                          : holdTrajectory(m0.p_P, m0.R_O);
    try {
      auto aoc = std::make_shared<AugmentedObjectController>(shipped.spec, sys, shipped.task, trajectory, aug.gains);
      if (aug.estimate_mass_scale != 1.0) {
        ModelOptions est_options = sys.options;
        est_options.gravity = sc.gravity;
        InertialEdit edit;
        edit.scale = aug.estimate_mass_scale;
        aoc->setEstimate(std::make_shared<RobotModel>(
                             RobotModel::fromUrdfString(sys.urdf_xml, shipped.name, est_options).withInertialEdit(edit)),
                         aug.estimate_mass_scale);
      }
      controller = aoc;
      grasp_sensor = aoc;
    } catch (const std::invalid_argument& e) {
      throw UsageError(sc.path + ": [controller] " + e.what());
    }
  } else if (sc.controller == "dextrous") {
    const ShippedMacroMini& shipped = *sc.macro_mini;
    const DextrousScenario& d = *sc.dextrous;
    const OperationalPoint point = shipped.operationalPoint();
    SimTK::State s0 = model->defaultState();
    model->setState(s0, q0, qdot0);
    TaskKinematics tk;
    computeTaskKinematics(*model, s0, point, tk);
    try {
      controller = std::make_shared<DextrousCoordinationController>(
          point, d.circle.from(tk.p_BP, tk.R_BL),
          partitionCoordinates(*model).mini, d.gains);
    } catch (const std::invalid_argument& e) {
      throw UsageError(sc.path + ": [controller] " + e.what());
    }
  } else if (sc.sensor) {
    controller = std::make_shared<ZeroTorqueController>();  // ticks for the sensor's samples
  }
  if (controller)
    controller->setRates(1.0 / sc.servo_rate, sc.parameter_rate > 0 ? 1.0 / sc.parameter_rate : 0.0);


  SimulationOptions sim_options;
  sim_options.duration = sc.duration;
  sim_options.output_period = 1.0 / sc.output_rate;
  sim_options.integrator = sc.integrator;
  sim_options.effort_limits = sc.effort_limits;
  std::unique_ptr<Simulation> sim;
  try {
    sim = std::make_unique<Simulation>(*model, q0, qdot0, sim_options);
  } catch (const std::exception& e) {
    throw UsageError(sc.path + ": the initial state: " + e.what());
  }
  if (controller) sim->setController(controller);
  std::shared_ptr<ForceSensor> sensor;
  if (sc.sensor) {
    sensor = std::make_shared<ForceSensor>(contact, *sc.sensor);
    const double dt = 1.0 / sc.servo_rate;
    sim->setSensor([sensor, dt](const SimTK::State& s) { return sensor->read(s, dt); });
  } else if (grasp_sensor) {  // the grasp wrenches the augmented-object controller regulates from
    sim->setSensor(graspWrenchSensor(grasp_sensor, *model));
  }


  urdf_xml_ = std::move(urdf_xml);
  label_ = std::move(label);
  contact_ = std::move(contact);
  model_ = std::move(model);
  q0_ = q0;
  qdot0_ = qdot0;
  controller_ = std::move(controller);
  grasp_sensor_ = std::move(grasp_sensor);
  sensor_ = std::move(sensor);
  sim_ = std::move(sim);
}

ScenarioSimulation::~ScenarioSimulation() = default;

void ScenarioSimulation::setController(std::shared_ptr<Controller> controller) {
  if (ran_) throw BadInput(sc_.path + ": setController after run()");
  if (!controller) throw BadInput(sc_.path + ": setController needs a controller");
  controller->setRates(1.0 / sc_.servo_rate, sc_.parameter_rate > 0 ? 1.0 / sc_.parameter_rate : 0.0);
  controller_ = std::move(controller);
  sim_->setController(controller_);
}

void ScenarioSimulation::checkRunBounds(const ScenarioRunOptions& o) const {
  const Scenario& sc = sc_;
  using detail::boundFigure;
  detail::checkWorkBound("--max-servo-ticks", o.max_servo_ticks);
  detail::checkWorkBound("--max-output-rows", o.max_output_rows);
  detail::checkWorkBound("--max-output-bytes", o.max_output_bytes);
  if (controller_) {
    const double rate = std::max(sc.servo_rate, sc.parameter_rate);
    const double ticks = sc.duration * rate;
    if (ticks > o.max_servo_ticks)
      throw UsageError(sc.path + ": the run needs " + boundFigure(ticks) + " servo ticks (duration " + boundFigure(sc.duration) + " s x " +
                       boundFigure(rate) + " Hz), more than --max-servo-ticks = " + boundFigure(o.max_servo_ticks) +
                       "; give --max-servo-ticks (Python: max_servo_ticks=) to run it anyway, or shorten [run] duration");
  }
  const double rows = std::floor(sc.duration * sc.output_rate) + 1;
  if (rows > o.max_output_rows)
    throw UsageError(sc.path + ": trajectory.csv would have " + boundFigure(rows) + " rows (duration " + boundFigure(sc.duration) + " s x output_rate " +
                     boundFigure(sc.output_rate) + " Hz), more than --max-output-rows = " + boundFigure(o.max_output_rows) +
                     "; give --max-output-rows (Python: max_output_rows=) to write it anyway, or lower [run] output_rate");
  std::ostringstream header;
  TrajectoryRecorder probe(*model_, header, sc.record_point, sensor_ != nullptr, controller_.get());
  const std::string h = header.str();
  const double columns = static_cast<double>(std::count(h.begin(), h.end(), ',') + 1);
  const double bytes = rows * columns * 24.0;
  if (bytes > o.max_output_bytes)
    throw UsageError(sc.path + ": trajectory.csv would be about " + boundFigure(bytes) + " bytes (" + boundFigure(rows) + " rows x " +
                     boundFigure(columns) + " columns x 24 bytes), more than --max-output-bytes = " + boundFigure(o.max_output_bytes) +
                     "; give --max-output-bytes (Python: max_output_bytes=) to write it anyway, or lower [run] output_rate");
}

ScenarioRunResult ScenarioSimulation::run(const ScenarioRunOptions& options) {
  if (ran_) throw BadInput(sc_.path + ": this ScenarioSimulation has already run; build a new one to run again");
  const Scenario& sc = sc_;
  const RobotModel* model = model_.get();
  Simulation* sim = sim_.get();
  const std::shared_ptr<Controller>& controller = controller_;
  const std::shared_ptr<ForceSensor>& sensor = sensor_;
  const Eigen::VectorXd& q0 = q0_;
  const std::string& label = label_;
  // The run folder (nothing exists until the input has been accepted).
  std::string run_id = options.run_id;
  if (run_id.empty()) {
    std::string stamp = utcStamp();
    for (char& c : stamp)
      if (c == ':') c = '-';
    run_id = stamp + "_" + toString(sc.integrator.kind);
    if (sc.osc) {
      std::string ns = sc.osc->null_space.describe();
      for (char& c : ns)
        if (c == ':') c = '-';
      run_id += "_" + ns;
    }
    if (sc.singularity) run_id += std::string("_") + toString(sc.singularity->options.strategy);
    if (sc.dextrous) run_id += sc.dextrous->gains.k_dextrous > 0 ? "_coordinated" : "_uncoordinated";
  }
  const fs::path out = options.out.empty() ? fs::path("notebooks-data") / sc.name / run_id : options.out;
  checkRunBounds(options);
  RunFolder folder(out);
  std::ostream& csv = folder.open("trajectory.csv");
  TrajectoryRecorder recorder(*model, csv, sc.record_point, sensor != nullptr, controller.get());
  ran_ = true;  // from here on the controller has run: even a failed run cannot be repeated
  // The callbacks capture this function's locals: they must not outlive it (simulation() stays
  // usable by a caller afterwards), also when the run throws.
  struct CallbackGuard {
    Simulation* sim;
    ~CallbackGuard() {
      sim->setRecorder(nullptr);
      sim->setProgress(nullptr);
    }
  } guard{sim};
  sim->setRecorder([&recorder](const Sample& s) { recorder.record(s); });
  ProgressDisplay progress("simulate " + fs::path(sc.path).stem().string(), "s simulated", sc.duration, options.quiet);
  sim->setProgress([&progress](double t, double) { progress.update(t); });
  const SimulationResult result = sim->run();
  progress.finish(result.t_end);
  csv.flush();  // commit() closes and checks it

  std::ifstream scenario_text(sc.path);
  nlohmann::json manifest = provenance();
  manifest["study"] = "simulate";
  manifest["scenario"] = {{"name", sc.name},
                          {"description", sc.description},
                          {"file", fs::absolute(sc.path).string()},
                          {"fnv1a64", fileHash(sc.path)},
                          {"text", std::string(std::istreambuf_iterator<char>(scenario_text), {})}};
  manifest["system"] = {{"label", label}, {"urdf", sc.robot}, {"urdf_fnv1a64", fileHash(sc.robot)},
                        {"nq", model->nq()}, {"nv", model->nv()}, {"loop_welds", model->loopWeldCount()},
                        {"gravity", std::vector<double>{sc.gravity.x(), sc.gravity.y(), sc.gravity.z()}}};
  {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : sc.systems_files) files.push_back({{"file", f}, {"fnv1a64", fileHash(f)}});
    manifest["system"]["systems_files"] = files;  // the user registries the system was found in
    nlohmann::json warnings = nlohmann::json::array();
    for (const auto& w : model->warnings()) warnings.push_back(w.message());
    manifest["system"]["warnings"] = warnings;  // inertia repairs, ignored tags (also printed by opspace simulate)
  }
  manifest["integrator"] = integratorJson(sc.integrator);
  manifest["seed"] = sc.seed;
  manifest["duration"] = sc.duration;
  manifest["controller"] = {{"type", sc.controller}, {"servo_rate_hz", sc.servo_rate},
                            {"parameter_rate_hz", sc.parameter_rate}};
  if (sc.osc) {
    manifest["controller"]["null_space"] = sc.osc->null_space.describe();
    manifest["controller"]["decoupling"] = sc.osc->gains.decoupled ? "full" : "none";
    manifest["controller"]["velocity_terms"] =
        sc.parameter_rate <= 0 ? "single rate" : sc.osc->gains.factor_velocity_terms ? "factored" : "held";
    manifest["controller"]["estimate_mass_scale"] = sc.osc->estimate.scale;
    const auto& payloads = sc.osc->estimate.point_masses;
    manifest["controller"]["estimate_payload"] = {{"link", payloads.empty() ? std::string() : payloads[0].link},
                                                  {"mass", payloads.empty() ? 0.0 : payloads[0].mass}};
  }
  if (sc.singularity) {
    const SingularityControlOptions& o = sc.singularity->options;
    manifest["controller"]["strategy"] = toString(o.strategy);
    manifest["controller"]["factor"] = o.factor;
    manifest["controller"]["eta"] = o.eta;
    manifest["controller"]["band"] = o.band;
    manifest["controller"]["command"] = toString(o.command);
    manifest["controller"]["rate_sign"] = o.rate_sign;
    manifest["controller"]["damping"] = o.damping;
    manifest["controller"]["truncation"] = o.truncation;
    manifest["q0"] = std::vector<double>(q0.data(), q0.data() + q0.size());
    if (const auto* ctrl = dynamic_cast<const SingularityController*>(controller.get())) {
      nlohmann::json events = nlohmann::json::array();
      for (const auto& e : ctrl->events()) events.push_back({{"t", e.t}, {"entered", e.entered}, {"s", e.s}});
      manifest["neighbourhood_events"] = events;
      manifest["summary"] = {{"peak_torque", ctrl->peakTorque()},
                             {"peak_torque_step", ctrl->peakTorqueStep()},
                             {"peak_transition_step", ctrl->peakTransitionStep()},
                             {"peak_perpendicular_error", ctrl->peakPerpendicularError()}};
    }
  }
  if (sc.dextrous) {
    const DextrousGains& g = sc.dextrous->gains;
    manifest["controller"]["k_dextrous"] = g.k_dextrous;
    manifest["controller"]["k_limit"] = g.k_limit;
    manifest["controller"]["kd_null"] = g.kd_null;
    manifest["controller"]["coordination"] = g.coordination == DextrousCoordination::Decoupled ? "decoupled" : "potential";
    manifest["controller"]["target"] = g.target.empty() ? nlohmann::json("mid-range") : nlohmann::json(g.target);
    manifest["system"]["macro_mini"] = sc.macro_mini->name;
    const CoordinatePartition part = partitionCoordinates(*model);
    manifest["system"]["macro_coordinates"] = part.macro;
    manifest["system"]["mini_coordinates"] = part.mini;
  }
  if (sc.augmented) {
    manifest["controller"]["split"] = toString(sc.augmented->gains.split);
    manifest["controller"]["squeeze_N"] = sc.augmented->squeeze;
    manifest["controller"]["tension_ki"] = sc.augmented->gains.tension_ki;
    manifest["controller"]["estimate_mass_scale"] = sc.augmented->estimate_mass_scale;
    manifest["system"]["multi_arm"] = sc.multi_arm->name;
  }
  manifest["complete"] = result.completed;
  manifest["failure"] = result.completed ? nlohmann::json(nullptr) : nlohmann::json(result.message);
  manifest["t_end"] = result.t_end;
  manifest["statistics"] = {{"rhs_evaluations", result.stats.rhs_evaluations}, {"steps", result.stats.steps},
                            {"projections", result.stats.projections},
                            {"reinitializations", result.stats.reinitializations},
                            {"servo_ticks", result.servo_ticks}, {"parameter_ticks", result.parameter_ticks},
                            {"samples", result.samples}, {"wall_seconds", result.wall_seconds}};
  {
    const LimitReport& L = result.limits;
    nlohmann::json events = nlohmann::json::array();
    for (const auto& e : L.events)
      events.push_back({{"kind", e.kind}, {"joint", e.joint}, {"t_start", e.t_start}, {"t_end", e.t_end}, {"peak", e.peak}});
    nlohmann::json efforts = nlohmann::json::object(), ranges = nlohmann::json::object();
    for (const auto& j : model->joints()) {
      if (j.mimic_of || j.nq != 1 || j.nu != 1) continue;
      const std::string name = model->coordinateNames()[static_cast<size_t>(j.q_index)];
      if (std::isfinite(j.effort) && j.effort > 0) efforts[name] = j.effort;
      if (std::isfinite(j.lower) || std::isfinite(j.upper))
        ranges[name] = {std::isfinite(j.lower) ? nlohmann::json(j.lower) : nlohmann::json(nullptr),
                        std::isfinite(j.upper) ? nlohmann::json(j.upper) : nlohmann::json(nullptr)};
    }
    manifest["limits"] = {{"joint_stops", sc.joint_stops},
                          {"efforts", efforts},
                          {"ranges", ranges},
                          {"effort_limits", sc.effort_limits},
                          {"stop_frequency", sc.stops.frequency},
                          {"stop_dissipation", sc.stops.dissipation},
                          {"saturated_ticks", L.saturated_ticks},
                          {"past_limit_ticks", L.past_limit_ticks},
                          {"peak_effort_ratio", L.peak_effort_ratio},
                          {"peak_past_limit", L.peak_past_limit},
                          {"events", events},
                          {"events_dropped", L.events_dropped}};
  }
  manifest["outputs"] = {"trajectory.csv"};
  folder.write("manifest.json", manifest.dump(2) + "\n");
  folder.commit();
  ScenarioRunResult res;
  res.folder = folder.final();
  res.simulation = result;
  res.rows = recorder.rows();
  return res;
}

}  // namespace opspace::studies

// Simulation from Python: a Model simulated by the SUNDIALS integrators under a sampled
// controller (zero-order hold), the controller either one of the C++ controllers or written in
// Python (called at every servo tick with the GIL taken: slower, see docs/python.md), and the
// trajectory returned as arrays. Scenario files run as `opspace simulate` runs them.
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <fstream>
#include <filesystem>
#include <random>

#include <pybind11/stl.h>

#include <opspace/control/controller.hpp>
#include <opspace/control/operational_space_controller.hpp>
#include <opspace/sim/simulation.hpp>
#include <opspace/studies/csv_table.hpp>
#include <opspace/studies/scenario.hpp>
#include <opspace/studies/scenario_simulation.hpp>

#include "bind.hpp"

namespace opspace::python {

namespace {

namespace fs = std::filesystem;

/// A controller written in Python: servo(t, q, qdot, wrench) -> tau, and optionally
/// update_parameters(t, q, qdot, wrench) and reset(). A Python exception raised in it ends the
/// run and reaches the caller of Simulation.run() unchanged.
class PythonController final : public Controller {
 public:
  explicit PythonController(py::object obj) : obj_(std::move(obj)) {
    if (py::hasattr(obj_, "servo")) {
      servo_ = obj_.attr("servo");
    } else if (PyCallable_Check(obj_.ptr())) {
      servo_ = obj_;
    } else {
      throw BadInput("controller: expected a callable servo(t, q, qdot, wrench) -> tau or an object with servo()");
    }
    if (py::hasattr(obj_, "update_parameters")) update_ = obj_.attr("update_parameters");
    if (py::hasattr(obj_, "reset")) reset_ = obj_.attr("reset");
  }
  ~PythonController() override {
    py::gil_scoped_acquire gil;
    servo_ = py::object();
    update_ = py::object();
    reset_ = py::object();
    obj_ = py::object();
  }
  std::string name() const override { return "python"; }
  void updateParameters(const ControllerContext& ctx) override {
    if (!update_) return;
    py::gil_scoped_acquire gil;
    update_(ctx.t, toNumpy(ctx.q), toNumpy(ctx.qdot), toNumpy(ctx.wrench));
  }
  void servo(const ControllerContext& ctx, Eigen::VectorXd& tau) override {
    py::gil_scoped_acquire gil;
    const py::object out = servo_(ctx.t, toNumpy(ctx.q), toNumpy(ctx.qdot), toNumpy(ctx.wrench));
    // A wrong-size or non-finite torque is the simulation's to report, as for a C++ controller
    // (the run ends there, the partial trajectory kept); what is not an array of numbers is bad input.
    tau = vectorArg(out, "the Python controller's torque at t = " + std::to_string(ctx.t), -1, true);
  }
  void reset() override {
    if (!reset_) return;
    py::gil_scoped_acquire gil;
    reset_();
  }

 private:
  py::object obj_, servo_, update_, reset_;
};

/// A C++ controller as Python holds it: the controller and the robots it is tied to. A
/// JointPdController is made for one robot (its joints, its cached state) and refuses another;
/// every robot a controller has run on is kept alive, so that a controller that recognises its
/// robot by address never meets a new robot at a freed one's address.
struct PyCppController {
  std::shared_ptr<Controller> controller;
  std::shared_ptr<const RobotModel> made_for;  ///< null: any robot (the operational-space controller)
  std::vector<std::shared_ptr<const RobotModel>> used_with;
};
struct PyJointPd : PyCppController {};
struct PyOsc : PyCppController {};

struct PySimulation {
  std::shared_ptr<const RobotModel> robot;
  Eigen::VectorXd q0, qdot0;
  SimulationOptions options;
  double servo_rate = 1000.0, parameter_rate = 0.0;
  std::shared_ptr<Controller> controller;
  bool ran = false;
  bool running = false;
};

struct PyTrajectory {
  std::vector<double> t;
  std::vector<Eigen::VectorXd> q, qdot, tau, wrench;
  SimulationResult result;
};

py::array_t<double> stack(const std::vector<Eigen::VectorXd>& rows, Eigen::Index width) {
  py::array_t<double> a({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(width)});
  auto w = a.mutable_unchecked<2>();
  for (size_t i = 0; i < rows.size(); ++i)
    for (Eigen::Index j = 0; j < width; ++j) w(static_cast<py::ssize_t>(i), j) = j < rows[i].size() ? rows[i][j] : 0.0;
  return a;
}

py::dict statsDict(const SimulationResult& r) {
  py::dict d;
  d["rhs_evaluations"] = r.stats.rhs_evaluations;
  d["steps"] = r.stats.steps;
  d["projections"] = r.stats.projections;
  d["reinitializations"] = r.stats.reinitializations;
  d["servo_ticks"] = r.servo_ticks;
  d["parameter_ticks"] = r.parameter_ticks;
  d["samples"] = r.samples;
  d["wall_seconds"] = r.wall_seconds;
  return d;
}

std::string uniqueTempName() {
  std::random_device rd;
  return "opspace-py-" + std::to_string(::getpid()) + "-" + std::to_string(rd());
}

}  // namespace

void bindSimulation(py::module_& m) {
  py::class_<PyCppController>(m, "Controller", "A C++ controller (sampled, two-rate).")
      .def_property_readonly("name", [](const PyCppController& c) { return c.controller->name(); })
      .def("reset", [](PyCppController& c) { c.controller->reset(); });
  py::class_<PyJointPd, PyCppController>(m, "JointPdController", "Joint PD with optional gravity compensation.")
      .def(py::init([](const PyModel& pm, const py::handle& q_desired, const py::handle& kp, const py::handle& kd,
                       bool gravity_compensation) {
             const RobotModel& r = pm.model.robot();
             const Eigen::Index n = static_cast<Eigen::Index>(JointPdController::actuatedJoints(r).size());
             auto gains = [&](const py::handle& h, const char* what) {
               if (py::isinstance<py::float_>(h) || py::isinstance<py::int_>(h))
                 return Eigen::VectorXd::Constant(n, finiteArg(h.cast<double>(), what)).eval();
               return vectorArg(h, what, n);
             };
             PyJointPd c;
             c.controller = std::make_shared<JointPdController>(r, vectorArg(q_desired, "q_desired", n), gains(kp, "kp"),
                                                                gains(kd, "kd"), gravity_compensation);
             c.made_for = pm.model.sharedRobot();
             return c;
           }),
           py::arg("model"), py::arg("q_desired"), py::arg("kp"), py::arg("kd"), py::arg("gravity_compensation") = true,
           "tau = kp (q_d - q) - kd qdot (+ g(q)); kp, kd a number or one per actuated joint.");
  py::class_<PyOsc, PyCppController>(
      m, "OperationalSpaceController",
      "The paper's unified controller (sections 4-5): Gamma = J^T (Lambda F* + mu + p) + N^T Gamma_0.")
      .def(py::init([](const OperationalPoint& point, const py::handle& position, const py::handle& R, double kp, double kv,
                       double kp_posture, double kd_posture, const std::string& null_space, bool decoupled,
                       const std::string& velocity_terms) {
             OperationalSpaceGains g;
             g.kp = kp;
             g.kv = kv;
             g.kp_posture = kp_posture;
             g.kd_posture = kd_posture;
             g.decoupled = decoupled;
             if (velocity_terms != "factored" && velocity_terms != "held")
               throw BadInput("OperationalSpaceController: velocity_terms must be 'factored' or 'held', got '" + velocity_terms + "'");
             g.factor_velocity_terms = velocity_terms == "factored";
             g.validate();
             const Eigen::Matrix3d Rm = R.is_none() ? Eigen::Matrix3d::Identity() : rotationArg(R, "rotation");
             PyOsc c;
             c.controller = std::make_shared<OperationalSpaceController>(point, holdTrajectory(vector3Arg(position, "position"), Rm), g,
                                                                         GeneralizedSelection::parse("all-motion"),
                                                                         Eigen::Matrix<double, 6, 1>::Zero(), NullSpaceInverse::parse(null_space));
             return c;
           }),
           py::arg("point"), py::arg("position"), py::arg("rotation") = py::none(), py::kw_only(), py::arg("kp") = 400.0,
           py::arg("kv") = 40.0, py::arg("kp_posture") = 0.0, py::arg("kd_posture") = 0.0,
           py::arg("null_space") = "dynamically-consistent", py::arg("decoupled") = true, py::arg("velocity_terms") = "factored",
           "Holds the point at `position` with `rotation` (base frame; the point's own task rows). velocity_terms: with a\n"
           "parameter rate, 'factored' (mu = Pi [qdot qdot], Pi at the parameter rate, qdot at the servo rate; paper\n"
           "section 4) or 'held' (mu at the parameter rate).");

  py::class_<PyTrajectory>(m, "Trajectory", "A simulated trajectory: t (N,), q (N, nq), qdot, tau (N, nv), wrench.")
      .def_property_readonly("t", [](const PyTrajectory& tr) { return toNumpy(Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(tr.t.data(), static_cast<Eigen::Index>(tr.t.size())))); })
      .def_property_readonly("q", [](const PyTrajectory& tr) { return stack(tr.q, tr.q.empty() ? 0 : tr.q[0].size()); })
      .def_property_readonly("qdot", [](const PyTrajectory& tr) { return stack(tr.qdot, tr.qdot.empty() ? 0 : tr.qdot[0].size()); })
      .def_property_readonly("tau", [](const PyTrajectory& tr) { return stack(tr.tau, tr.tau.empty() ? 0 : tr.tau[0].size()); },
                             "The torques held at each sample time.")
      .def_property_readonly("wrench", [](const PyTrajectory& tr) {
        Eigen::Index w = 0;
        for (const Eigen::VectorXd& x : tr.wrench) w = std::max(w, x.size());
        return stack(tr.wrench, w);
      })
      .def_property_readonly("completed", [](const PyTrajectory& tr) { return tr.result.completed; })
      .def_property_readonly("message", [](const PyTrajectory& tr) { return tr.result.message; }, "The failure, when not completed.")
      .def_property_readonly("t_end", [](const PyTrajectory& tr) { return tr.result.t_end; })
      .def_property_readonly("stats", [](const PyTrajectory& tr) { return statsDict(tr.result); })
      .def("__len__", [](const PyTrajectory& tr) { return tr.t.size(); });

  py::class_<PySimulation>(m, "Simulation",
                           "A Model simulated from (q0, qdot0) by a SUNDIALS integrator (or Simbody's RKM) under a\n"
                           "sampled controller held between servo ticks (zero-order hold).")
      .def(py::init([](const PyModel& pm, const py::handle& q0, const py::handle& qdot0, double duration, double output_rate,
                       const std::string& integrator, double rtol, double atol, double servo_rate, double parameter_rate) {
             PySimulation s;
             s.robot = pm.model.sharedRobot();
             s.q0 = qArg(pm.model, q0);
             s.qdot0 = qdotArg(pm.model, qdot0);
             if (!(duration > 0) || !std::isfinite(duration)) throw BadInput("duration must be > 0 and finite");
             if (!(output_rate > 0) || !std::isfinite(output_rate)) throw BadInput("output_rate must be > 0 and finite (Hz)");
             if (!(servo_rate > 0) || !std::isfinite(servo_rate)) throw BadInput("servo_rate must be > 0 and finite (Hz)");
             if (!(parameter_rate >= 0) || !std::isfinite(parameter_rate)) throw BadInput("parameter_rate must be >= 0 (Hz; 0: none)");
             if (!(rtol > 0 && rtol < 1) || !(atol > 0 && std::isfinite(atol))) throw BadInput("rtol must be in (0, 1) and atol > 0");
             s.options.duration = duration;
             s.options.output_period = 1.0 / output_rate;
             s.options.integrator.kind = parseIntegratorKind(integrator);
             s.options.integrator.rtol = rtol;
             s.options.integrator.atol = atol;
             s.servo_rate = servo_rate;
             s.parameter_rate = parameter_rate;
             return s;
           }),
           py::arg("model"), py::arg("q0"), py::arg("qdot0") = py::none(), py::kw_only(), py::arg("duration") = 1.0,
           py::arg("output_rate") = 100.0, py::arg("integrator") = "cvode-bdf", py::arg("rtol") = 1e-8, py::arg("atol") = 1e-10,
           py::arg("servo_rate") = 1000.0, py::arg("parameter_rate") = 0.0,
           "integrator: cvode-adams | cvode-bdf | arkode-erk | ida | simbody-rkm; rates in Hz (parameter_rate 0: no slow layer).")
      .def("set_controller", [](PySimulation& s, const py::object& c) {
             if (s.running) throw BadInput("set_controller: this Simulation is running");
             if (c.is_none()) {
               s.controller.reset();
               return;
             }
             if (py::isinstance<PyCppController>(c)) {
               PyCppController& cpp = c.cast<PyCppController&>();
               if (cpp.made_for && cpp.made_for != s.robot) {
                 if (JointPdController::actuatedJoints(*cpp.made_for) != JointPdController::actuatedJoints(*s.robot) ||
                     cpp.made_for->nq() != s.robot->nq())
                   throw BadInput("set_controller: this " + cpp.controller->name() + " controller was made for '" +
                                  cpp.made_for->name() + "', whose joints differ from those of '" + s.robot->name() + "'");
               }
               if (std::find(cpp.used_with.begin(), cpp.used_with.end(), s.robot) == cpp.used_with.end())
                 cpp.used_with.push_back(s.robot);
               // The controller itself is shared: the rates set below are this simulation's.
               s.controller = cpp.controller;
             } else {
               s.controller = std::make_shared<PythonController>(c);
             }
             s.controller->setRates(1.0 / s.servo_rate, s.parameter_rate > 0 ? 1.0 / s.parameter_rate : 0.0);
           }, py::arg("controller"),
           "A C++ controller, or Python: a callable servo(t, q, qdot, wrench) -> tau or an object with servo()\n"
           "(and optionally update_parameters() and reset()); None: zero torque.")
      .def("run", [](PySimulation& s) {
             if (s.ran) throw BadInput("this Simulation has already run; make a new one to run again");
             s.ran = true;
             auto tr = std::make_unique<PyTrajectory>();
             // What the run uses, taken while the GIL is held (no other Python thread changes it then).
             const std::shared_ptr<const RobotModel> robot_owner = s.robot;
             const std::shared_ptr<Controller> controller = s.controller;
             const Eigen::VectorXd q0 = s.q0, qdot0 = s.qdot0;
             const SimulationOptions options = s.options;
             s.running = true;
             struct Running {
               bool& flag;
               ~Running() { flag = false; }
             } running{s.running};
             {
               py::gil_scoped_release release;
               Simulation sim(*robot_owner, q0, qdot0, options);
               if (controller) sim.setController(controller);
               PyTrajectory* out = tr.get();
               const RobotModel* robot = robot_owner.get();
               sim.setRecorder([out, robot](const Sample& x) {
                 out->t.push_back(x.t);
                 out->q.push_back(robot->q(x.state));
                 out->qdot.push_back(robot->qdot(x.state));
                 out->tau.push_back(x.tau);
                 out->wrench.push_back(x.wrench);
               });
               tr->result = sim.run();
             }
             return tr;
           }, "Runs the simulation once: a Trajectory (completed False with a message when the integrator or the\n"
              "controller failed part-way; the partial trajectory is kept).");

  m.def("_simulate_scenario",
        [](const std::string& path, const std::string& out, const py::dict& overrides, bool quiet,
           const py::object& max_servo_ticks, const py::object& max_output_rows, const py::object& max_output_bytes) {
          studies::Scenario sc = studies::loadScenario(path);
          studies::ScenarioOverrides o;
          for (const auto& kv : overrides) {
            const std::string key = py::str(kv.first);
            const py::handle v = kv.second;
            if (key == "integrator") o.integrator = castArg<std::string>(v, "integrator");
            else if (key == "duration") o.duration = castArg<double>(v, "duration");
            else if (key == "estimate_mass_scale") o.estimate_mass_scale = castArg<double>(v, "estimate_mass_scale");
            else if (key == "tension_ki") o.tension_ki = castArg<double>(v, "tension_ki");
            else if (key == "split") o.split = castArg<std::string>(v, "split");
            else if (key == "decoupling") o.decoupling = castArg<std::string>(v, "decoupling");
            else if (key == "velocity_terms") o.velocity_terms = castArg<std::string>(v, "velocity_terms");
            else if (key == "parameter_rate") o.parameter_rate = castArg<double>(v, "parameter_rate");
            else if (key == "k_dextrous") o.k_dextrous = castArg<double>(v, "k_dextrous");
            else if (key == "k_limit") o.k_limit = castArg<double>(v, "k_limit");
            else if (key == "strategy") o.strategy = castArg<std::string>(v, "strategy");
            else if (key == "null_space") o.null_space = castArg<std::string>(v, "null_space");
            else throw BadInput("simulate: unknown override '" + key + "' (integrator, duration, estimate_mass_scale, tension_ki, "
                                "split, decoupling, velocity_terms, parameter_rate, k_dextrous, k_limit, strategy, null_space)");
          }
          studies::applyOverrides(sc, o);
          studies::ScenarioRunOptions ro;  // None: the library's bound, as the CLI's default
          if (!max_servo_ticks.is_none()) ro.max_servo_ticks = castArg<double>(max_servo_ticks, "max_servo_ticks");
          if (!max_output_rows.is_none()) ro.max_output_rows = castArg<double>(max_output_rows, "max_output_rows");
          if (!max_output_bytes.is_none()) ro.max_output_bytes = castArg<double>(max_output_bytes, "max_output_bytes");
          fs::path folder = out;
          const bool temporary = out.empty();
          if (temporary) folder = fs::temp_directory_path() / uniqueTempName();
          studies::ScenarioRunResult r;
          studies::CsvTable table;
          std::string manifest;
          {
            py::gil_scoped_release release;
            struct Cleanup {  // the temporary folder goes, also when the run or the read fails
              const fs::path& folder;
              bool active;
              ~Cleanup() {
                std::error_code ec;
                if (active) fs::remove_all(folder, ec);
              }
            } cleanup{folder, temporary};
            studies::ScenarioSimulation simulation(std::move(sc));
            ro.out = folder;
            ro.quiet = quiet;
            r = simulation.run(ro);
            table = studies::readCsvTable((r.folder / "trajectory.csv").string());
            std::ifstream in(r.folder / "manifest.json");
            manifest.assign(std::istreambuf_iterator<char>(in), {});
          }
          py::dict columns;
          for (size_t c = 0; c < table.header.size(); ++c) {
            py::array_t<double> a(static_cast<py::ssize_t>(table.rows.size()));
            double* p = a.mutable_data();
            for (size_t i = 0; i < table.rows.size(); ++i) p[i] = table.rows[i][c];
            columns[py::str(table.header[c])] = a;
          }
          py::dict d;
          d["columns"] = columns;
          d["header"] = table.header;
          d["completed"] = r.simulation.completed;
          d["message"] = r.simulation.message;
          d["t_end"] = r.simulation.t_end;
          d["stats"] = statsDict(r.simulation);
          d["manifest"] = manifest;
          d["folder"] = temporary ? py::object(py::none()) : py::object(py::str(r.folder.string()));
          return d;
        },
        py::arg("path"), py::arg("out"), py::arg("overrides"), py::arg("quiet"), py::arg("max_servo_ticks") = py::none(),
        py::arg("max_output_rows") = py::none(), py::arg("max_output_bytes") = py::none());
}

}  // namespace opspace::python

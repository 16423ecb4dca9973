// opspace.Model, opspace.OperationalPoint, opspace.Data, opspace.Result and opspace.compute:
// the Model/Data API of <opspace/model.hpp>, <opspace/data.hpp> and <opspace/compute.hpp>.
#include <limits>

#include <Eigen/Eigenvalues>
#include <pybind11/stl.h>

#include <opspace/model/inertial_edit.hpp>
#include <opspace/systems/shipped_models.hpp>

#include "bind.hpp"

namespace opspace::python {

namespace {

TaskSelection taskArg(const py::handle& task) {
  if (py::isinstance<py::str>(task)) return TaskSelection::parse(task.cast<std::string>());
  std::vector<int> rows;
  try {
    for (const py::handle r : py::iter(task)) {
      if (!isIndex(r)) throw BadInput("task: expected a text such as 'position' or 'vx,vy,wz', or row indices 0-5");
      rows.push_back(castArg<int>(r, "task"));
    }
  } catch (const py::error_already_set&) {
    throw BadInput("task: expected a text such as 'position' or 'vx,vy,wz', or row indices 0-5");
  }
  return TaskSelection::fromRows(rows);
}

OperationalPoint makePoint(const std::string& link, const py::handle& point, const py::handle& task,
                           const py::handle& R_BT) {
  OperationalPoint p;
  if (link.empty()) throw BadInput("OperationalPoint: the link name is empty");
  p.link = link;
  p.p_L = vector3Arg(point, "point");
  p.task = taskArg(task);
  if (!R_BT.is_none()) p.R_BT = rotationArg(R_BT, "R_BT");
  return p;
}

std::vector<OperationalPoint> pointsArg(const py::handle& points, const py::handle& tip, const py::handle& point,
                                        const py::handle& task) {
  if (!points.is_none()) {
    if (!tip.is_none()) throw BadInput("give either tip= or points=, not both");
    std::vector<OperationalPoint> out;
    for (const py::handle p : py::iter(points)) {
      if (!py::isinstance<OperationalPoint>(p)) throw BadInput("points: expected a list of opspace.OperationalPoint");
      out.push_back(p.cast<OperationalPoint>());
    }
    if (out.empty()) throw BadInput("points: the list is empty (a model needs at least one operational point)");
    return out;
  }
  if (tip.is_none()) throw BadInput("give tip= (the link carrying the operational point) or points=");
  return {makePoint(castArg<std::string>(tip, "tip"), point, task, py::none())};
}

ModelOptions optionsFrom(const py::handle& gravity, const std::string& fixed_joints) {
  ModelOptions o;
  o.gravity = vector3Arg(gravity, "gravity");
  if (fixed_joints == "merge")
    o.fixed_joints = FixedJointPolicy::Merge;
  else if (fixed_joints == "weld")
    o.fixed_joints = FixedJointPolicy::Weld;
  else
    throw BadInput("fixed_joints: expected 'merge' or 'weld', got '" + fixed_joints + "'");
  return o;
}


py::object optionalMatrix(const std::optional<Eigen::MatrixXd>& m) {
  return m ? py::object(toNumpy(*m)) : py::object(py::none());
}
py::object optionalVector(const std::optional<Eigen::VectorXd>& v) {
  return v ? py::object(toNumpy(*v)) : py::object(py::none());
}

/// A Result reading point `point` of `data`, which it keeps alive (no copy).
PyResult resultOf(const Model& model, const std::shared_ptr<const Data>& data, int point) {
  return PyResult{std::shared_ptr<const OperationalSpaceModel>(data, &data->result(point)), model, point};
}

/// A Result holding its own copy (data.result(i) of a user's Data, which the next compute changes).
PyResult snapshot(const Model& model, const Data& data, int point) {
  return PyResult{std::make_shared<const OperationalSpaceModel>(data.result(point)), model, point};
}

double conditionOfA(const Eigen::MatrixXd& A) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  const double lo = es.eigenvalues().minCoeff(), hi = es.eigenvalues().maxCoeff();
  return lo > 0 ? hi / lo : std::numeric_limits<double>::infinity();
}

InertialEdit editArg(double scale, const py::handle& link_scales, const py::handle& point_masses) {
  InertialEdit e;
  e.scale = scale;
  if (!link_scales.is_none()) {
    if (!py::isinstance<py::dict>(link_scales)) throw BadInput("link_scales: expected a dict {link: factor}");
    for (const auto& kv : py::reinterpret_borrow<py::dict>(link_scales))
      e.link_scales.emplace_back(castArg<std::string>(kv.first, "link_scales key"), castArg<double>(kv.second, "link_scales factor"));
  }
  if (!point_masses.is_none()) {
    for (const py::handle pm : py::iter(point_masses)) {
      if (!py::isinstance<py::tuple>(pm) && !py::isinstance<py::list>(pm))
        throw BadInput("point_masses: expected (link, mass, point) triples");
      const py::sequence t = py::reinterpret_borrow<py::sequence>(pm);
      if (t.size() != 3) throw BadInput("point_masses: expected (link, mass, point) triples");
      InertialEdit::PointMass p;
      p.link = castArg<std::string>(t[0], "point_masses link");
      p.mass = castArg<double>(t[1], "point_masses mass");
      p.p_L = vectorArg(t[2], "point_masses point", 3, true);
      e.point_masses.push_back(p);
    }
  }
  return e;
}

}  // namespace

namespace {

/// Computes into a free pooled Data and returns it (Results keep it), or, when every pooled Data
/// is held by kept Results, into the scratch Data and returns null (Results then copy).
std::shared_ptr<Data> computePooled(PyModel& pm, const py::handle& q, const py::handle& qdot,
                                    const OperationalSpaceOptions& options) {
  const VectorView qv(q, "q", pm.model.nq()), qdv(qdot, "qdot", pm.model.nv(), true);
  std::shared_ptr<Data> data = pm.freeData();
  compute(pm.model, data ? *data : pm.scratch(), qv.map(), qdv.map(), options);
  return data;
}

PyResult pooledResult(PyModel& pm, const std::shared_ptr<Data>& data, int k) {
  return data ? resultOf(pm.model, data, k) : snapshot(pm.model, pm.scratch(), k);
}

}  // namespace

PyResult modelCompute(PyModel& pm, const py::handle& q, const py::handle& qdot, int point, const OperationalSpaceOptions& options) {
  const int k = pointArg(pm.model, point);
  return pooledResult(pm, computePooled(pm, q, qdot, options), k);
}

std::shared_ptr<Data> PyModel::freeData() const {
  for (const std::shared_ptr<Data>& d : pool_)
    if (d.use_count() == 1) return d;
  if (pool_.size() >= 4) return nullptr;
  pool_.push_back(std::make_shared<Data>(model));
  return pool_.back();
}

Data& PyModel::scratch() const {
  if (!scratch_) scratch_ = std::make_unique<Data>(model);
  return *scratch_;
}

OperationalSpaceOptions optionsArg(const std::string& policy, double relative_tolerance) {
  OperationalSpaceOptions o;
  if (policy != "exact") o.inverse = RegularizedInverse::parse(policy);  // exact: the default, no parse
  if (!(relative_tolerance > 0 && relative_tolerance < 1))
    throw BadInput("relative_tolerance must be in (0, 1), got " + std::to_string(relative_tolerance));
  o.relative_tolerance = relative_tolerance;
  return o;
}

Eigen::VectorXd qArg(const Model& model, const py::handle& q) { return vectorArg(q, "q", model.nq()); }

Eigen::VectorXd qdotArg(const Model& model, const py::handle& qdot) {
  if (qdot.is_none()) return Eigen::VectorXd::Zero(model.nv());
  return vectorArg(qdot, "qdot", model.nv());
}

int pointArg(const Model& model, int point) {
  if (point < 0 || point >= model.pointCount())
    throw BadInput("point " + std::to_string(point) + ": the model '" + model.name() + "' has " +
                   std::to_string(model.pointCount()) + " operational point(s)");
  return point;
}

void bindModel(py::module_& m) {
  py::class_<OperationalPoint>(m, "OperationalPoint",
                               "A point fixed on a link, its task frame and the task rows (paper section 3.1).")
      .def(py::init([](const std::string& link, const py::object& point, const py::object& task, const py::object& R_BT) {
             return makePoint(link, point, task, R_BT);
           }),
           py::arg("link"), py::arg("point") = py::make_tuple(0.0, 0.0, 0.0), py::arg("task") = "full",
           py::arg("R_BT") = py::none(),
           "link: the URDF link; point: its position in the link frame (m); task: 'full', 'position',\n"
           "'orientation', 'planar', rows such as 'vx,vy,wz', or row indices of [v; w] (eq. 5);\n"
           "R_BT: the task frame in the base frame (default: the base frame).")
      .def_property_readonly("link", [](const OperationalPoint& p) { return p.link; })
      .def_property_readonly("point", [](const OperationalPoint& p) { return toNumpy3(p.p_L); })
      .def_property_readonly("R_BT", [](const OperationalPoint& p) { return toNumpy3x3(p.R_BT); })
      .def_property_readonly("task", [](const OperationalPoint& p) { return p.task.describe(); },
                             "The task rows as names, e.g. 'vx,vy,vz,wx,wy,wz'.")
      .def_property_readonly("rows", [](const OperationalPoint& p) { return p.task.rows; })
      .def("__repr__", [](const OperationalPoint& p) {
        return "OperationalPoint(link='" + p.link + "', point=[" + std::to_string(p.p_L.x()) + ", " +
               std::to_string(p.p_L.y()) + ", " + std::to_string(p.p_L.z()) + "], task='" + p.task.describe() + "')";
      });

  py::class_<PyResult>(m, "Result",
                       "The operational-space model of one point at one state (eqs. 1, 4-5, 17, 21, 23, 24, 26).\n"
                       "Every array is a fresh float64 copy. Lambda, Lambda_eigenvalues, Jbar, N_T, mu and p are\n"
                       "None where Lambda^-1 is rank deficient under the exact policy (`singular`).")
      .def_property_readonly("A", [](const PyResult& r) { return toNumpy(r.osm->joint.A); }, "Joint-space kinetic energy matrix (n x n), eq. 1.")
      .def_property_readonly("b", [](const PyResult& r) { return toNumpy(r.osm->joint.b); }, "Centrifugal and Coriolis joint forces (n).")
      .def_property_readonly("g", [](const PyResult& r) { return toNumpy(r.osm->joint.g); }, "Gravity joint forces (n): the torque that holds the arm.")
      .def_property_readonly("J_o", [](const PyResult& r) { return toNumpy(r.osm->task.J_o); }, "Basic Jacobian (6 x n), rows [v; w] in the task frame (eq. 5).")
      .def_property_readonly("Jdot_qdot_o", [](const PyResult& r) { return toNumpy(r.osm->task.Jdot_qdot_o); }, "J_o-dot qdot (6).")
      .def_property_readonly("J", [](const PyResult& r) { return toNumpy(r.osm->task.J); }, "The task's rows of J_o (m x n).")
      .def_property_readonly("Jdot_qdot", [](const PyResult& r) { return toNumpy(r.osm->task.Jdot_qdot); }, "J-dot qdot (m).")
      .def_property_readonly("position", [](const PyResult& r) { return toNumpy3(r.osm->task.p_BP); }, "The point in the base frame (m).")
      .def_property_readonly("R_BL", [](const PyResult& r) { return toNumpy3x3(r.osm->task.R_BL); }, "The link's orientation in the base frame.")
      .def_property_readonly("Lambda_inv", [](const PyResult& r) { return toNumpy(r.osm->Lambda_inv); }, "J A^-1 J^T (m x m), eq. 17.")
      .def_property_readonly("Lambda_inv_eigenvalues", [](const PyResult& r) { return toNumpy(r.osm->Lambda_inv_eigenvalues); }, "Ascending.")
      .def_property_readonly("Lambda", [](const PyResult& r) { return optionalMatrix(r.osm->Lambda); }, "Operational-space kinetic energy matrix (m x m) or None.")
      .def_property_readonly("Lambda_eigenvalues", [](const PyResult& r) { return optionalVector(r.osm->Lambda_eigenvalues); }, "Ascending, or None.")
      .def_property_readonly("Jbar", [](const PyResult& r) { return optionalMatrix(r.osm->Jbar); }, "Dynamically consistent inverse A^-1 J^T Lambda (n x m), eq. 21, or None.")
      .def_property_readonly("N_T", [](const PyResult& r) { return optionalMatrix(r.osm->N_T); }, "Null-space projector I - J^T Jbar^T (n x n), eq. 26, or None.")
      .def_property_readonly("mu", [](const PyResult& r) { return optionalVector(r.osm->mu); }, "Centrifugal and Coriolis forces at the point (m), eq. 23, or None.")
      .def_property_readonly("p", [](const PyResult& r) { return optionalVector(r.osm->p); }, "Gravity forces at the point (m), eq. 24, or None.")
      .def_property_readonly("rank", [](const PyResult& r) { return r.osm->rank; }, "Numerical rank of Lambda^-1.")
      .def_property_readonly("singular", [](const PyResult& r) { return r.osm->singular; })
      .def_property_readonly("det_JJT", [](const PyResult& r) { return r.osm->det_JJT; }, "det(J J^T).")
      .def_property_readonly("cond_Lambda_inv", [](const PyResult& r) { return r.osm->cond_Lambda_inv; }, "l_max / l_min of Lambda^-1 (inf when l_min <= 0).")
      .def_property_readonly("cond_Lambda", [](const PyResult& r) { return r.osm->cond_Lambda_inv; }, "Equal to cond_Lambda_inv (Lambda's eigenvalues are the reciprocals).")
      .def_property_readonly("cond_A", [](const PyResult& r) { return conditionOfA(r.osm->joint.A); }, "l_max / l_min of A.")
      .def_property_readonly("point", [](const PyResult& r) { return r.point; }, "Index of the operational point.")
      .def_property_readonly("link", [](const PyResult& r) { return r.model.point(r.point).link; })
      .def_property_readonly("task", [](const PyResult& r) { return r.model.point(r.point).task.describe(); })
      .def("__repr__", [](const PyResult& r) {
        return "<opspace.Result point " + std::to_string(r.point) + " on '" + r.model.point(r.point).link + "' (" +
               r.model.point(r.point).task.describe() + "): rank " +
               std::to_string(r.osm->rank) + (r.osm->singular ? ", singular>" : ">");
      });

  py::class_<PyModel>(m, "Model",
                      "A robot and its operational points (immutable; share it between threads).\n"
                      "Load one with Model.from_urdf, Model.from_urdf_string or Model.shipped.")
      .def_static(
          "from_urdf",
          [](const std::string& path, const py::object& tip, const py::object& point, const py::object& task,
             const py::object& points, const py::object& gravity, const std::string& fixed_joints, const std::string& route) {
            return PyModel(Model::fromUrdfFile(path, pointsArg(points, tip, point, task), optionsFrom(gravity, fixed_joints),
                                               parseModelRoute(route)));
          },
          py::arg("path"), py::arg("tip") = py::none(), py::arg("point") = py::make_tuple(0.0, 0.0, 0.0),
          py::arg("task") = "full", py::arg("points") = py::none(), py::arg("gravity") = py::make_tuple(0.0, 0.0, -9.81),
          py::arg("fixed_joints") = "merge", py::arg("route") = "kernel",
          "Loads a URDF file with one operational point (tip, point, task) or several (points=[OperationalPoint]).\n"
          "gravity in the base frame (m/s^2); fixed_joints 'merge' or 'weld'; route 'kernel' or 'simbody'.")
      .def_static(
          "from_urdf_string",
          [](const std::string& xml, const std::string& source, const py::object& tip, const py::object& point,
             const py::object& task, const py::object& points, const py::object& gravity, const std::string& fixed_joints,
             const std::string& route) {
            return PyModel(Model::fromUrdfString(xml, source, pointsArg(points, tip, point, task),
                                                 optionsFrom(gravity, fixed_joints), parseModelRoute(route)));
          },
          py::arg("xml"), py::arg("source") = "<string>", py::arg("tip") = py::none(),
          py::arg("point") = py::make_tuple(0.0, 0.0, 0.0), py::arg("task") = "full", py::arg("points") = py::none(),
          py::arg("gravity") = py::make_tuple(0.0, 0.0, -9.81), py::arg("fixed_joints") = "merge",
          py::arg("route") = "kernel", "Loads URDF text; `source` names it in messages.")
      .def_static("shipped", [](const std::string& name, const std::string& route) { return PyModel(shippedModel(name, parseModelRoute(route))); },
                  py::arg("name"), py::arg("route") = "kernel",
                  "A shipped robot, macro/mini or multi-arm system with its registry's operational point.")
      .def_static("shipped_names", &shippedModelNames, "The names Model.shipped accepts.")
      .def_property_readonly("name", [](const PyModel& pm) { return pm.model.name(); })
      .def_property_readonly("source", [](const PyModel& pm) { return pm.model.robot().source(); })
      .def_property_readonly("nq", [](const PyModel& pm) { return pm.model.nq(); }, "Number of independent coordinates.")
      .def_property_readonly("nv", [](const PyModel& pm) { return pm.model.nv(); }, "Number of independent speeds.")
      .def_property_readonly("dof", [](const PyModel& pm) { return pm.model.nv(); }, "Degrees of freedom (= nv).")
      .def_property_readonly("joint_names", [](const PyModel& pm) { return pm.model.robot().coordinateNames(); },
                             "The coordinates of q, in order (movable URDF joints in document order).")
      .def_property_readonly("speed_names", [](const PyModel& pm) { return pm.model.robot().speedNames(); })
      .def_property_readonly("link_names", [](const PyModel& pm) { return pm.model.robot().linkNames(); })
      .def_property_readonly("lower_limits", [](const PyModel& pm) { return toNumpy(pm.model.robot().lowerLimits()); }, "Per coordinate (-inf: none).")
      .def_property_readonly("upper_limits", [](const PyModel& pm) { return toNumpy(pm.model.robot().upperLimits()); }, "Per coordinate (inf: none).")
      .def_property_readonly("velocity_limits", [](const PyModel& pm) {
            Eigen::VectorXd v = Eigen::VectorXd::Constant(pm.model.nv(), std::numeric_limits<double>::infinity());
            for (const JointInfo& j : pm.model.robot().joints())
              for (int k = 0; j.u_index >= 0 && k < j.nu; ++k) v[j.u_index + k] = j.velocity;
            return toNumpy(v);
          }, "Per speed, from the URDF (inf: none).")
      .def_property_readonly("effort_limits", [](const PyModel& pm) {
            Eigen::VectorXd v = Eigen::VectorXd::Constant(pm.model.nv(), std::numeric_limits<double>::infinity());
            for (const JointInfo& j : pm.model.robot().joints())
              for (int k = 0; j.u_index >= 0 && k < j.nu; ++k) v[j.u_index + k] = j.effort;
            return toNumpy(v);
          }, "Per speed, from the URDF (inf: none).")
      .def_property_readonly("gravity", [](const PyModel& pm) { return toNumpy3(pm.model.robot().options().gravity); })
      .def_property_readonly("points", [](const PyModel& pm) { return pm.model.points(); })
      .def_property_readonly("point_count", [](const PyModel& pm) { return pm.model.pointCount(); })
      .def_property_readonly("route", [](const PyModel& pm) { return std::string(toString(pm.model.route())); }, "'kernel' or 'simbody': the route in use.")
      .def_property_readonly("requested_route", [](const PyModel& pm) { return std::string(toString(pm.model.requestedRoute())); })
      .def_property_readonly("fallback_reason", [](const PyModel& pm) { return pm.model.fallbackReason(); }, "Why the Simbody route is used ('' on the kernel).")
      .def("describe_route", [](const PyModel& pm) { return pm.model.describeRoute(); })
      .def_property_readonly("warnings", [](const PyModel& pm) {
            std::vector<std::string> w;
            for (const ModelWarning& mw : pm.model.robot().warnings()) w.push_back(mw.message());
            return w;
          }, "What the URDF loader noted (file:line: element: problem).")
      .def_property_readonly("loop_welds", [](const PyModel& pm) { return pm.model.robot().loopWeldCount(); }, "Closed-chain welds.")
      .def("with_route", [](const PyModel& pm, const std::string& route) { return PyModel(pm.model.withRoute(parseModelRoute(route))); },
           py::arg("route"), "The same robot and points by another route (the robot is shared).")
      .def("with_points", [](const PyModel& pm, const py::object& points) {
             return PyModel(pm.model.withPoints(pointsArg(points, py::none(), py::none(), py::none())));
           }, py::arg("points"), "The same robot with other operational points.")
      .def("with_inertial_edit", [](const PyModel& pm, double scale, const py::object& link_scales, const py::object& point_masses) {
             return PyModel(pm.model.withInertialEdit(editArg(scale, link_scales, point_masses)));
           }, py::arg("scale") = 1.0, py::arg("link_scales") = py::none(), py::arg("point_masses") = py::none(),
           "The robot with its mass properties edited in memory: every link's mass and inertia times `scale`,\n"
           "named links times link_scales[link], and point masses [(link, kg, point in the link frame)] welded on.")
      .def("create_data", [](const PyModel& pm) { return PyData(pm); }, "A Data for this model (one per thread).")
      .def("compute", [](PyModel& pm, const py::handle& q, const py::handle& qdot) {
             return modelCompute(pm, q, qdot, 0, OperationalSpaceOptions{});
           },
           py::arg("q"), py::arg("qdot"),
           "The operational-space model of point 0 at (q, qdot), exact policy: a Result (the fast call).")
      .def("compute", [](PyModel& pm, const py::handle& q, const py::handle& qdot, int point, const std::string& policy,
                         double relative_tolerance) {
             return modelCompute(pm, q, qdot, point, optionsArg(policy, relative_tolerance));
           },
           py::arg("q"), py::arg("qdot") = py::none(), py::kw_only(), py::arg("point") = 0, py::arg("policy") = "exact",
           py::arg("relative_tolerance") = 1e-8,
           "The operational-space model of one point at (q, qdot): a Result. policy: 'exact' (Lambda etc. None\n"
           "at a singularity), 'truncate[:t]' or 'damp[:rho]' (relative to Lambda^-1's largest eigenvalue).")
      .def("compute_all", [](PyModel& pm, const py::handle& q, const py::handle& qdot, const std::string& policy,
                             double relative_tolerance) {
             const std::shared_ptr<Data> data = computePooled(pm, q, qdot, optionsArg(policy, relative_tolerance));
             std::vector<PyResult> out;
             for (int k = 0; k < pm.model.pointCount(); ++k) out.push_back(pooledResult(pm, data, k));
             return out;
           },
           py::arg("q"), py::arg("qdot") = py::none(), py::kw_only(), py::arg("policy") = "exact",
           py::arg("relative_tolerance") = 1e-8, "A Result for every operational point (one joint-space pass).")
      .def("__repr__", [](const PyModel& pm) {
        return "<opspace.Model '" + pm.model.name() + "': " + std::to_string(pm.model.nv()) + " dof, " +
               std::to_string(pm.model.pointCount()) + " point(s), route " + pm.model.describeRoute() + ">";
      });

  py::class_<PyData>(m, "Data", "The per-thread workspace and outputs of one Model (Pinocchio's Model/Data split).")
      .def(py::init<const PyModel&>(), py::arg("model"))
      .def("result", [](const PyData& d, int point) {
             if (d.data->computeCount() == 0) throw BadInput("Data.result: nothing computed yet (call compute first)");
             return snapshot(d.model, *d.data, pointArg(d.model, point));
           },
           py::arg("point") = 0, "A snapshot of point `point` at the last compute().")
      .def("compute", [](PyData& d, const py::handle& q, const py::handle& qdot) {
             const VectorView qv(q, "q", d.model.nq()), qdv(qdot, "qdot", d.model.nv(), true);
             compute(d.model, *d.data, qv.map(), qdv.map());
           }, py::arg("q"), py::arg("qdot"),
           "Fills this Data at (q, qdot) (exact policy): the fastest call from Python. With keywords:\n"
           "compute(q, qdot=None, *, policy='exact', relative_tolerance=1e-8).")
      .def("compute", [](PyData& d, const py::handle& q, const py::handle& qdot, const std::string& policy,
                         double relative_tolerance) {
             const VectorView qv(q, "q", d.model.nq()), qdv(qdot, "qdot", d.model.nv(), true);
             compute(d.model, *d.data, qv.map(), qdv.map(), optionsArg(policy, relative_tolerance));
           }, py::arg("q"), py::arg("qdot") = py::none(), py::kw_only(), py::arg("policy") = "exact",
           py::arg("relative_tolerance") = 1e-8)
      .def_property_readonly("model", [](const PyData& d) { return PyModel(d.model); }, "The Model this Data was made for.")
      .def_property_readonly("compute_count", [](const PyData& d) { return d.data->computeCount(); });

  m.def("compute",
        [](const PyModel& pm, PyData& d, const py::handle& q, const py::handle& qdot) {
          if (!pm.model.sameAs(d.model)) throw BadInput("compute: this Data was made for another Model ('" + d.model.name() + "')");
          const VectorView qv(q, "q", pm.model.nq()), qdv(qdot, "qdot", pm.model.nv(), true);
          compute(pm.model, *d.data, qv.map(), qdv.map());
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("qdot"),
        "Fills `data` at (q, qdot), exact policy (the fast call); read it with data.result(i).");
  m.def("compute",
        [](const PyModel& pm, PyData& d, const py::handle& q, const py::handle& qdot, const std::string& policy,
           double relative_tolerance) {
          if (!pm.model.sameAs(d.model)) throw BadInput("compute: this Data was made for another Model ('" + d.model.name() + "')");
          const VectorView qv(q, "q", pm.model.nq()), qdv(qdot, "qdot", pm.model.nv(), true);
             compute(pm.model, *d.data, qv.map(), qdv.map(), optionsArg(policy, relative_tolerance));
        },
        py::arg("model"), py::arg("data"), py::arg("q"), py::arg("qdot") = py::none(), py::kw_only(),
        py::arg("policy") = "exact", py::arg("relative_tolerance") = 1e-8,
        "Fills `data` with every operational point's model at (q, qdot); read it with data.result(i).");
}

}  // namespace opspace::python

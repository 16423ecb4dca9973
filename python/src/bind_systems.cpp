// Composed systems and the theorem verifiers: a macro/mini from the user's URDFs (section 6)
// with Theorem 2 (eq. 29), N arms holding an object as one closed chain (section 7) with
// Theorem 3 (eqs. 33-36), and Theorem 1 (section 5, eqs. 19-21) on any Result.
#include <fstream>
#include <sstream>

#include <pybind11/stl.h>

#include <opspace/analysis/augmented_object.hpp>
#include <opspace/analysis/dynamic_consistency.hpp>
#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/model/multi_arm.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/system_registry.hpp>

#include "bind.hpp"

namespace opspace::python {

namespace {

std::string readUrdf(const std::string& path, const std::string& what) {
  std::ifstream in(path);
  if (!in) throw BadInput(what + ": cannot read '" + path + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// URDF text from a path or from the text itself (xml given).
void urdfArg(const py::object& path, const py::object& xml, const std::string& what, std::string& text, std::string& source) {
  if (!xml.is_none()) {
    if (!path.is_none()) throw BadInput(what + ": give the file or the text (" + what + "_xml), not both");
    text = castArg<std::string>(xml, what + "_xml");
    source = what + " (URDF text)";
    return;
  }
  if (path.is_none()) throw BadInput(what + ": the URDF file (or " + what + "_xml) is missing");
  source = castArg<std::string>(path, what);
  text = readUrdf(source, what);
}

/// opspace.MacroMini: a mini mounted on a macro, composed into one system (links "macro/...",
/// "mini/..."), its operational point on the mini.
struct PyMacroMini {
  MacroMiniModel mm;
  std::shared_ptr<PyModel> model;
  std::string tip;
};

PyMacroMini makeMacroMini(ShippedMacroMini shipped, const ModelOptions& options) {
  PyMacroMini out;
  out.mm.shipped = shipped;
  out.mm.system = composeMacroMini(shipped.spec);
  out.mm.model = std::make_shared<RobotModel>(RobotModel::fromUrdfString(out.mm.system.urdf_xml, shipped.name, options));
  out.mm.partition = partitionCoordinates(*out.mm.model);
  if (out.mm.shipped.nominal_q.size() == 0) out.mm.shipped.nominal_q = Eigen::VectorXd::Zero(out.mm.model->nq());
  out.model = std::make_shared<PyModel>(Model(out.mm.model, {shipped.operationalPoint()}));
  out.tip = shipped.tip;
  return out;
}

ReducedInertiaCheck theorem2(const PyMacroMini& mm, const py::handle& q_in) {
  const Model& model = mm.model->model;
  const Eigen::VectorXd q = qArg(model, q_in);
  Data* data = &mm.model->scratch();
  compute(model, *data, q, Eigen::VectorXd::Zero(model.nv()));
  const OperationalSpaceModel& r = data->result(0);
  return checkReducedInertia(r.joint.A, r.task.J, mm.mm.partition.macro, mm.mm.partition.mini);
}

/// opspace.MultiArm: the analysis owns the closed chain's RobotModel; every Model made from it
/// holds the analysis through an aliasing shared_ptr, so no Data, Simulation or copy outlives it.
struct PyAugmented {
  MultiArmSpec spec;
  std::shared_ptr<const AugmentedObjectAnalysis> analysis;
  std::shared_ptr<PyModel> model;
  void finish() {
    model = std::make_shared<PyModel>(
        Model(std::shared_ptr<const RobotModel>(analysis, &analysis->model()), {analysis->objectPoint()}));
  }
};

ArmMount armArg(const py::object& urdf, const py::object& urdf_xml, const std::string& tip, const py::handle& base_xyz,
                const py::handle& base_rpy, const py::handle& grasp_xyz, const py::handle& grasp_rpy,
                const py::handle& q_guess) {
  ArmMount a;
  urdfArg(urdf, urdf_xml, "arm", a.urdf_xml, a.source);
  a.tip_link = tip;
  a.p_base = vector3Arg(base_xyz, "base_xyz");
  a.R_base = rotationFromRpy(vector3Arg(base_rpy, "base_rpy"));
  a.p_grasp = vector3Arg(grasp_xyz, "grasp_xyz");
  a.R_grasp = rotationFromRpy(vector3Arg(grasp_rpy, "grasp_rpy"));
  if (!q_guess.is_none()) a.q_guess = vectorArg(q_guess, "q_guess");
  return a;
}

}  // namespace

void bindSystems(py::module_& m) {
  py::class_<ReducedInertiaCheck>(m, "ReducedInertiaCheck",
                                  "Theorem 2 (eq. 29) at one configuration: Lambda <= Lambda_mini in the Loewner order.")
      .def_property_readonly("Lambda_inv", [](const ReducedInertiaCheck& c) { return toNumpy(c.Lambda_inv); })
      .def_property_readonly("Lambda_mini_inv", [](const ReducedInertiaCheck& c) { return toNumpy(c.Lambda_mini_inv); })
      .def_property_readonly("Lambda_macro_inv", [](const ReducedInertiaCheck& c) { return toNumpy(c.Lambda_macro_inv); })
      .def_property_readonly("mu", [](const ReducedInertiaCheck& c) { return toNumpy(c.mu); }, "Ascending eigenvalues of Lambda^-1.")
      .def_property_readonly("mu_mini", [](const ReducedInertiaCheck& c) { return toNumpy(c.mu_mini); })
      .def_property_readonly("relative_margin", [](const ReducedInertiaCheck& c) { return toNumpy(c.relative_margin); },
                             "1 - lambda_k(Lambda) / lambda_k(Lambda_mini), k = 1 the largest.")
      .def_readonly("worst_k", &ReducedInertiaCheck::worst_k)
      .def_readonly("worst_margin", &ReducedInertiaCheck::worst_margin)
      .def_readonly("loewner_min", &ReducedInertiaCheck::loewner_min, "Smallest eigenvalue of Lambda^-1 - Lambda_mini^-1.")
      .def_readonly("closed_form_residual", &ReducedInertiaCheck::closed_form_residual)
      .def_readonly("free_mini_jacobian_norm", &ReducedInertiaCheck::free_mini_jacobian_norm)
      .def_readonly("tolerance", &ReducedInertiaCheck::tolerance)
      .def_readonly("mini_singular", &ReducedInertiaCheck::mini_singular)
      .def_readonly("holds", &ReducedInertiaCheck::holds);
  m.def("check_reduced_inertia",
        [](const py::handle& A, const py::handle& J, const py::handle& macro, const py::handle& mini) {
          const Eigen::MatrixXd Am = matrixArg(A, "A");
          const Eigen::MatrixXd Jm = matrixArg(J, "J", -1, Am.rows());
          const int n = static_cast<int>(Am.rows());
          return checkReducedInertia(Am, Jm, indexListArg(macro, "macro", n), indexListArg(mini, "mini", n));
        },
        py::arg("A"), py::arg("J"), py::arg("macro"), py::arg("mini"),
        "Theorem 2 (eq. 29) from A, J and the macro's and the mini's coordinate indices.");
  m.def("effective_mass", [](const py::handle& Li, const py::handle& u) {
          const Eigen::MatrixXd L = matrixArg(Li, "Lambda_inv");
          if (L.rows() != L.cols()) throw BadInput("Lambda_inv: expected a square matrix");
          return effectiveMass(L, vectorArg(u, "u", L.rows()));
        }, py::arg("Lambda_inv"), py::arg("u"), "1 / (u^T Lambda^-1 u): the effective mass along the unit direction u.");

  py::class_<PyMacroMini>(m, "MacroMini",
                          "A mini-manipulator mounted on a link of a macro-manipulator, as one Simbody system (section 6).")
      .def(py::init([](const py::object& macro, const py::object& mini, const std::string& mount_link, const std::string& tip,
                       const py::handle& point, const std::string& task, const py::handle& mount_xyz, const py::handle& mount_rpy,
                       const py::handle& gravity, const std::string& name, const py::object& macro_xml, const py::object& mini_xml) {
             ShippedMacroMini s;
             s.name = name;
             s.spec.name = name;
             urdfArg(macro, macro_xml, "macro", s.spec.macro_urdf_xml, s.spec.macro_source);
             urdfArg(mini, mini_xml, "mini", s.spec.mini_urdf_xml, s.spec.mini_source);
             s.spec.mount_link = mount_link;
             s.spec.mount_xyz = vector3Arg(mount_xyz, "mount_xyz");
             s.spec.mount_R = rotationFromRpy(vector3Arg(mount_rpy, "mount_rpy"));
             s.tip = tip;
             s.point = vector3Arg(point, "point");
             s.task = TaskSelection::parse(task).describe();
             ModelOptions o;
             o.gravity = vector3Arg(gravity, "gravity");
             return makeMacroMini(s, o);
           }),
           py::arg("macro") = py::none(), py::arg("mini") = py::none(), py::kw_only(), py::arg("mount_link"), py::arg("tip"),
           py::arg("point") = py::make_tuple(0.0, 0.0, 0.0), py::arg("task") = "full",
           py::arg("mount_xyz") = py::make_tuple(0.0, 0.0, 0.0), py::arg("mount_rpy") = py::make_tuple(0.0, 0.0, 0.0),
           py::arg("gravity") = py::make_tuple(0.0, 0.0, -9.81), py::arg("name") = "macro_mini",
           py::arg("macro_xml") = py::none(), py::arg("mini_xml") = py::none(),
           "macro, mini: URDF files (or macro_xml=, mini_xml= URDF text); mount_link: the macro's link carrying\n"
           "the mini's base at mount_xyz, mount_rpy; tip: the mini's link carrying the point.")
      .def_static("shipped", [](const std::string& name) { return makeMacroMini(findShippedMacroMini(name), ModelOptions{}); },
                  py::arg("name"), "A shipped macro/mini system (systems/macro_mini.toml).")
      .def_static("from_registry", [](const std::string& name, const std::vector<std::string>& systems) {
             return makeMacroMini(SystemRegistry::withFiles(systems).macroMini(name), ModelOptions{});
           }, py::arg("name"), py::arg("systems"),
           "A macro/mini system by name, shipped or in the registries `systems` (docs/systems.md).")
      .def_static("split", [](const std::string& urdf, const std::string& mini_first_joint, const std::string& tip,
                              const py::handle& point, const std::string& task) {
             return makeMacroMini(macroMiniFromCombinedUrdf(urdf, mini_first_joint, tip, vector3Arg(point, "point"), task),
                                  ModelOptions{});
           }, py::arg("urdf"), py::kw_only(), py::arg("mini_first_joint"), py::arg("tip"),
           py::arg("point") = py::make_tuple(0.0, 0.0, 0.0), py::arg("task") = "full",
           "One description of the whole split at mini_first_joint: the mini is its subtree (opspace theorem2 --urdf).")
      .def_property_readonly("model", [](const PyMacroMini& mm) { return *mm.model; }, "The composed system's Model.")
      .def_property_readonly("macro", [](const PyMacroMini& mm) { return mm.mm.partition.macro; }, "The macro's indices into q.")
      .def_property_readonly("mini", [](const PyMacroMini& mm) { return mm.mm.partition.mini; }, "The mini's indices into q.")
      .def_property_readonly("urdf_xml", [](const PyMacroMini& mm) { return mm.mm.system.urdf_xml; })
      .def_property_readonly("mount_link", [](const PyMacroMini& mm) { return mm.mm.system.mount_link; })
      .def_property_readonly("nominal_q", [](const PyMacroMini& mm) { return toNumpy(mm.mm.shipped.nominal_q); })
      .def("check_theorem2", &theorem2, py::arg("q"),
           "Theorem 2 (eq. 29) at q: the composed system's Lambda against the mini's alone.")
      .def("mini_alone", [](const PyMacroMini& mm, const py::handle& q) {
             MiniAlone alone = miniAloneAt(mm.mm, qArg(mm.model->model, q));
             auto robot = std::make_shared<const RobotModel>(std::move(alone.model));
             return py::make_tuple(PyModel(Model(robot, {mm.mm.shipped.miniPoint()})), toNumpy(alone.q));
           }, py::arg("q"),
           "(Model, q_mini): the mini alone, its base welded at the mount frame's pose at q (the second route).");

  py::class_<DynamicConsistencyReport>(m, "DynamicConsistencyReport", "Theorem 1 (eqs. 19-21) at one state.")
      .def_readonly("n", &DynamicConsistencyReport::n)
      .def_readonly("m", &DynamicConsistencyReport::m)
      .def_readonly("cond_A", &DynamicConsistencyReport::cond_A)
      .def_readonly("cond_Lambda_inv", &DynamicConsistencyReport::cond_Lambda_inv)
      .def_readonly("generalized_inverse", &DynamicConsistencyReport::generalized_inverse, "|J Jbar - I|, relative.")
      .def_readonly("eq20", &DynamicConsistencyReport::eq20, "|J A^-1 N^T|_2 / |J A^-1|_2 (eq. 20).")
      .def_readonly("minimum_energy", &DynamicConsistencyReport::minimum_energy)
      .def_readonly("eq20_pseudo_inverse", &DynamicConsistencyReport::eq20_pseudo_inverse)
      .def_readonly("eq20_damped", &DynamicConsistencyReport::eq20_damped)
      .def_readonly("damping", &DynamicConsistencyReport::damping)
      .def_property_readonly("uniqueness", [](const DynamicConsistencyReport& r) {
        py::list l;
        for (const UniquenessSample& s : r.uniqueness) l.append(py::make_tuple(s.distance, s.eq20_residual));
        return l;
      }, "(|J# - Jbar|, eq. 20 residual of J#) for random generalized inverses J#.")
      .def_readonly("tolerance", &DynamicConsistencyReport::tolerance)
      .def_readonly("energy_tolerance", &DynamicConsistencyReport::energy_tolerance)
      .def_readonly("uniqueness_slope", &DynamicConsistencyReport::uniqueness_slope)
      .def_property_readonly("passed", &DynamicConsistencyReport::passed);
  m.def("check_dynamic_consistency",
        [](const PyResult& r, int samples, unsigned seed, double damping) {
          if (!r.osm->Lambda) throw BadInput("check_dynamic_consistency: the result is singular (rank " + std::to_string(r.osm->rank) +
                                             "): Theorem 1 needs Lambda");
          if (samples < 0) throw BadInput("uniqueness_samples must be >= 0");
          DynamicConsistencyOptions o;
          o.uniqueness_samples = samples;
          o.seed = seed;
          o.dls_damping = finiteArg(damping, "dls_damping");
          return checkDynamicConsistency(*r.osm, o);
        },
        py::arg("result"), py::kw_only(), py::arg("uniqueness_samples") = 8, py::arg("seed") = 20261213u,
        py::arg("dls_damping") = 1e-2, "Theorem 1 (dynamic consistency, eqs. 19-21) on a Result.");

  py::class_<ArmMount>(m, "ArmMount", "One arm of a multi-arm system: its URDF, tip, base pose and grasp on the object.")
      .def(py::init(&armArg), py::arg("urdf") = py::none(), py::kw_only(), py::arg("urdf_xml") = py::none(), py::arg("tip"),
           py::arg("base_xyz") = py::make_tuple(0.0, 0.0, 0.0), py::arg("base_rpy") = py::make_tuple(0.0, 0.0, 0.0),
           py::arg("grasp_xyz") = py::make_tuple(0.0, 0.0, 0.0), py::arg("grasp_rpy") = py::make_tuple(0.0, 0.0, 0.0),
           py::arg("q_guess") = py::none())
      .def_readonly("tip", &ArmMount::tip_link)
      .def_readonly("source", &ArmMount::source);
  py::class_<AugmentedObjectReport>(m, "AugmentedObjectReport",
                                    "Theorem 3 (eqs. 33-36): the additive route against Simbody's constrained dynamics.")
      .def_property_readonly("Lambda_additive", [](const AugmentedObjectReport& r) { return toNumpy(r.additive.Lambda); })
      .def_property_readonly("mu_additive", [](const AugmentedObjectReport& r) { return toNumpy(r.additive.mu); })
      .def_property_readonly("p_additive", [](const AugmentedObjectReport& r) { return toNumpy(r.additive.p); })
      .def_property_readonly("Lambda_constrained", [](const AugmentedObjectReport& r) { return toNumpy(r.constrained.Lambda); })
      .def_property_readonly("mu_constrained", [](const AugmentedObjectReport& r) { return toNumpy(r.constrained.mu); })
      .def_property_readonly("p_constrained", [](const AugmentedObjectReport& r) { return toNumpy(r.constrained.p); })
      .def_property_readonly("Lambda_object", [](const AugmentedObjectReport& r) { return toNumpy(r.object.Lambda); })
      .def_property_readonly("Lambda_arms", [](const AugmentedObjectReport& r) {
        py::list l;
        for (const AugmentedObjectTerms& t : r.arms) l.append(toNumpy(t.Lambda));
        return l;
      })
      .def_readonly("lambda_error", &AugmentedObjectReport::lambda_error)
      .def_readonly("mu_error", &AugmentedObjectReport::mu_error)
      .def_readonly("p_error", &AugmentedObjectReport::p_error)
      .def_readonly("cond_Lambda", &AugmentedObjectReport::cond_Lambda)
      .def_readonly("constraint_error", &AugmentedObjectReport::constraint_error)
      .def_readonly("singular_arm", &AugmentedObjectReport::singular_arm);

  py::class_<PyAugmented>(m, "MultiArm",
                          "N arms rigidly holding one object, a closed chain in Simbody (section 7), with Theorem 3.")
      .def(py::init([](const py::handle& arms, double mass, const py::handle& size, const py::handle& point, bool planar,
                       const std::string& task, const py::handle& gravity, const std::string& name) {
             PyAugmented a;
             a.spec.name = name;
             for (const py::handle h : py::iter(arms)) {
               if (!py::isinstance<ArmMount>(h)) throw BadInput("arms: expected a list of opspace.ArmMount");
               a.spec.arms.push_back(castArg<ArmMount>(h, "arms"));
             }
             a.spec.object.mass = finiteArg(mass, "mass");
             a.spec.object.size = vector3Arg(size, "size");
             a.spec.object.point = vector3Arg(point, "point");
             a.spec.object.planar = planar;
             a.analysis = std::make_shared<const AugmentedObjectAnalysis>(a.spec, TaskSelection::parse(task), vector3Arg(gravity, "gravity"));
             a.finish();
             return a;
           }),
           py::arg("arms"), py::kw_only(), py::arg("mass") = 1.0, py::arg("size") = py::make_tuple(0.2, 0.3, 0.1),
           py::arg("point") = py::make_tuple(0.0, 0.0, 0.0), py::arg("planar") = false, py::arg("task") = "full",
           py::arg("gravity") = py::make_tuple(0.0, 0.0, -9.81), py::arg("name") = "multi_arm",
           "arms: [ArmMount]; the object a uniform box of `mass` kg and `size` m with the operational point\n"
           "at `point` in its frame; planar: the object on a planar joint; task: rows at the object's point.")
      .def_static("shipped", [](const std::string& name) {
             const ShippedMultiArm s = findShippedMultiArm(name);
             PyAugmented a;
             a.spec = s.spec;
             a.analysis = std::make_shared<const AugmentedObjectAnalysis>(a.spec, s.task, s.gravity);
             a.finish();
             return a;
           }, py::arg("name"), "A shipped multi-arm system (systems/multi_arm.toml).")
      .def_static("from_registry", [](const std::string& name, const std::vector<std::string>& systems) {
             const ShippedMultiArm s = SystemRegistry::withFiles(systems).multiArm(name);
             PyAugmented a;
             a.spec = s.spec;
             a.analysis = std::make_shared<const AugmentedObjectAnalysis>(a.spec, s.task, s.gravity);
             a.finish();
             return a;
           }, py::arg("name"), py::arg("systems"),
           "A multi-arm system by name, shipped or in the registries `systems` (docs/systems.md).")
      .def_property_readonly("model", [](const PyAugmented& a) { return *a.model; },
                             "The closed chain's Model (Simbody route), its point on the object.")
      .def("arm_indices", [](const PyAugmented& a, size_t k) {
             if (k >= a.spec.arms.size()) throw BadInput("arm " + std::to_string(k) + ": the system has " + std::to_string(a.spec.arms.size()) + " arms");
             return armCoordinates(a.analysis->model(), a.analysis->system(), k);
           }, py::arg("k"), "Arm k's indices into q.")
      .def("assemble", [](const PyAugmented& a, const py::handle& p_WO, const py::handle& R_WO, double tolerance) {
             const Eigen::Matrix3d R = R_WO.is_none() ? Eigen::Matrix3d::Identity() : rotationArg(R_WO, "R_WO");
             return toNumpy(assembleMultiArm(a.analysis->model(), a.analysis->system(), a.spec, R, vector3Arg(p_WO, "p_WO"), tolerance));
           }, py::arg("p_WO"), py::arg("R_WO") = py::none(), py::arg("tolerance") = 1e-10,
           "q of the closed chain with the object at (R_WO, p_WO), by Simbody's Assembler.")
      .def("check_theorem3", [](const PyAugmented& a, const py::handle& q, const py::handle& qdot) {
             const Model& model = a.model->model;
             return a.analysis->at(qArg(model, q), qdotArg(model, qdot));
           }, py::arg("q"), py::arg("qdot") = py::none(),
           "Theorem 3 at a closed-chain state: Lambda_+, mu_+, p_+ by the additive route and by Simbody.");
}

}  // namespace opspace::python

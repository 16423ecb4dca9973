// Orientation representations and the task in x-coordinates (paper section 4, E(x)), the
// singularity measures and analytic factors (section 8), and the force distribution among
// arms holding an object (section 7, eq. 37).
#include <pybind11/stl.h>

#include <opspace/control/force_distribution.hpp>
#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/systems/shipped_singularities.hpp>

#include "bind.hpp"

namespace opspace::python {

namespace {

struct PyTaskCoordinates {
  TaskCoordinates tc;
};

py::object opt(const std::optional<Eigen::MatrixXd>& m) { return m ? py::object(toNumpy(*m)) : py::object(py::none()); }
py::object opt(const std::optional<Eigen::VectorXd>& v) { return v ? py::object(toNumpy(*v)) : py::object(py::none()); }

std::vector<Eigen::Vector3d> pointListArg(const py::handle& obj, const std::string& what) {
  std::vector<Eigen::Vector3d> out;
  const Eigen::MatrixXd M = matrixArg(obj, what, -1, 3);
  for (Eigen::Index i = 0; i < M.rows(); ++i) out.emplace_back(M.row(i).transpose());
  return out;
}

std::vector<SqueezePair> pairsArg(const py::handle& obj, const std::string& what) {
  std::vector<SqueezePair> out;
  for (const py::handle h : py::iter(obj)) {
    if (!py::isinstance<py::tuple>(h) && !py::isinstance<py::list>(h)) throw BadInput(what + ": expected (i, j, tension) triples");
    const py::sequence t = py::reinterpret_borrow<py::sequence>(h);
    if (t.size() != 3 || !isIndex(t[0]) || !isIndex(t[1])) throw BadInput(what + ": expected (i, j, tension) triples");
    SqueezePair p;
    p.i = castArg<int>(t[0], what + " i");
    p.j = castArg<int>(t[1], what + " j");
    p.tension = finiteArg(castArg<double>(t[2], what + " tension"), what + " tension");
    out.push_back(p);
  }
  return out;
}

std::vector<Eigen::VectorXd> wrenchListArg(const py::handle& obj, const std::string& what) {
  std::vector<Eigen::VectorXd> out;
  for (const py::handle h : py::iter(obj)) out.push_back(vectorArg(h, what));
  return out;
}

py::list toList(const std::vector<Eigen::VectorXd>& v) {
  py::list l;
  for (const Eigen::VectorXd& x : v) l.append(toNumpy(x));
  return l;
}

TaskSelection taskText(const std::string& t) { return TaskSelection::parse(t); }

}  // namespace

void bindOrientation(py::module_& m) {
  using Rep = OrientationRepresentation;
  py::class_<Rep>(m, "OrientationRepresentation",
                  "An orientation representation x_r with E(x) (paper section 4): 'euler-zyz', 'euler-zyx',\n"
                  "'dcm', 'quaternion' or 'rotvec'.")
      .def(py::init([](const std::string& name) { return Rep::parse(name); }), py::arg("name"))
      .def_static("all", [] {
        std::vector<std::string> names;
        for (const Rep& r : Rep::all()) names.push_back(r.name());
        return names;
      }, "Every representation's name.")
      .def_property_readonly("name", &Rep::name)
      .def_property_readonly("size", &Rep::size, "m_r: 3, 3, 9, 4, 3")
      .def_property_readonly("minimal", &Rep::minimal)
      .def_property_readonly("coordinate_names", &Rep::coordinateNames)
      .def("from_rotation", [](const Rep& r, const py::handle& R, const py::handle& reference) {
             const Eigen::Matrix3d Rm = rotationArg(R, "R");
             if (reference.is_none()) return toNumpy(r.fromRotation(Rm));
             const Eigen::VectorXd ref = vectorArg(reference, "reference", r.size());
             return toNumpy(r.fromRotation(Rm, &ref));
           }, py::arg("R"), py::arg("reference") = py::none(),
           "The coordinates of R; with `reference`, the equivalent set nearest to it.")
      .def("to_rotation", [](const Rep& r, const py::handle& x) { return toNumpy3x3(r.toRotation(vectorArg(x, "x", r.size()))); }, py::arg("x"))
      .def("E", [](const Rep& r, const py::handle& x, double margin) { return toNumpy(r.E(vectorArg(x, "x", r.size()), margin)); },
           py::arg("x"), py::arg("singular_margin") = Rep::kDefaultSingularMargin,
           "E(x) (m_r x 3): x_r-dot = E(x) w. Raises RepresentationSingularity where margin(x) <= singular_margin.")
      .def("E_plus", [](const Rep& r, const py::handle& x) { return toNumpy(r.Eplus(vectorArg(x, "x", r.size()))); }, py::arg("x"),
           "E^+(x) (3 x m_r), always finite: w = E^+ x_r-dot.")
      .def("E_dot", [](const Rep& r, const py::handle& x, const py::handle& xdot, double margin) {
             return toNumpy(r.Edot(vectorArg(x, "x", r.size()), vectorArg(xdot, "xdot", r.size()), margin));
           }, py::arg("x"), py::arg("xdot"), py::arg("singular_margin") = Rep::kDefaultSingularMargin)
      .def("margin", [](const Rep& r, const py::handle& x) { return r.margin(vectorArg(x, "x", r.size())); }, py::arg("x"),
           "Distance to the representation's singularity (1 for the singularity-free sets).")
      .def("coordinate_error", [](const Rep& r, const py::handle& xd, const py::handle& x) {
             return toNumpy(r.coordinateError(vectorArg(xd, "x_desired", r.size()), vectorArg(x, "x", r.size())));
           }, py::arg("x_desired"), py::arg("x"), "x_d - x with wrap-around handled.")
      .def("normalized", [](const Rep& r, const py::handle& x) { return toNumpy(r.normalized(vectorArg(x, "x", r.size()))); }, py::arg("x"))
      .def("__repr__", [](const Rep& r) { return "OrientationRepresentation('" + r.name() + "')"; });

  py::class_<PyTaskCoordinates>(m, "TaskCoordinates",
                                "The task in x-coordinates (position, then the orientation representation): x, xdot, E^+,\n"
                                "and where the representation is regular E, E_dot, J = E J_o, Jdot_qdot, and Lambda, mu, p\n"
                                "in x (None at a representation singularity or where the basic model is singular).")
      .def_property_readonly("representation", [](const PyTaskCoordinates& t) { return t.tc.representation; })
      .def_property_readonly("names", [](const PyTaskCoordinates& t) { return t.tc.names; })
      .def_property_readonly("x", [](const PyTaskCoordinates& t) { return toNumpy(t.tc.x); })
      .def_property_readonly("xdot", [](const PyTaskCoordinates& t) { return toNumpy(t.tc.xdot); })
      .def_property_readonly("E_plus", [](const PyTaskCoordinates& t) { return toNumpy(t.tc.E_plus); })
      .def_property_readonly("margin", [](const PyTaskCoordinates& t) { return t.tc.margin; })
      .def_property_readonly("representation_singular", [](const PyTaskCoordinates& t) { return t.tc.representation_singular; })
      .def_property_readonly("E", [](const PyTaskCoordinates& t) { return opt(t.tc.E); })
      .def_property_readonly("E_dot", [](const PyTaskCoordinates& t) { return opt(t.tc.E_dot); })
      .def_property_readonly("J", [](const PyTaskCoordinates& t) { return opt(t.tc.J); })
      .def_property_readonly("Jdot_qdot", [](const PyTaskCoordinates& t) { return opt(t.tc.Jdot_qdot); })
      .def_property_readonly("Lambda", [](const PyTaskCoordinates& t) { return opt(t.tc.Lambda); })
      .def_property_readonly("mu", [](const PyTaskCoordinates& t) { return opt(t.tc.mu); })
      .def_property_readonly("p", [](const PyTaskCoordinates& t) { return opt(t.tc.p); });

  py::object model_cls = m.attr("Model");
  model_cls.attr("task_coordinates") = py::cpp_function(
      [](PyModel& pm, const py::handle& q, const py::handle& qdot, const std::string& representation, int point,
         const py::handle& reference, double singular_margin, const std::string& policy) {
        const int k = pointArg(pm.model, point);
        const Rep rep = Rep::parse(representation);
        const Eigen::VectorXd qd = qdotArg(pm.model, qdot);
        Data* data = &pm.scratch();
        compute(pm.model, *data, qArg(pm.model, q), qd, optionsArg(policy, 1e-8));
        PyTaskCoordinates out;
        if (reference.is_none()) {
          computeTaskCoordinates(data->result(k), pm.model.point(k), qd, rep, out.tc, nullptr, singular_margin);
        } else {
          const Eigen::VectorXd ref = vectorArg(reference, "reference");
          computeTaskCoordinates(data->result(k), pm.model.point(k), qd, rep, out.tc, &ref, singular_margin);
        }
        return out;
      },
      py::name("task_coordinates"), py::is_method(model_cls), py::arg("q"), py::arg("qdot") = py::none(),
      py::arg("representation") = "quaternion", py::kw_only(), py::arg("point") = 0, py::arg("reference") = py::none(),
      py::arg("singular_margin") = Rep::kDefaultSingularMargin, py::arg("policy") = "exact",
      "The task of point `point` in x-coordinates with an orientation representation (section 4).");

  py::class_<JacobianSvd>(m, "JacobianSvd", "The singular value decomposition of a Jacobian and its measures (section 8).")
      .def_property_readonly("sigma", [](const JacobianSvd& s) { return toNumpy(s.sigma); }, "Singular values, descending.")
      .def_property_readonly("U", [](const JacobianSvd& s) { return toNumpy(s.U); })
      .def_property_readonly("V", [](const JacobianSvd& s) { return toNumpy(s.V); })
      .def_readonly("measure", &JacobianSvd::measure, "det J (m = n) or det(J J^T) (m < n).")
      .def_readonly("condition", &JacobianSvd::condition, "sigma_max / sigma_min (inf at a singularity).")
      .def_readonly("rank", &JacobianSvd::rank);
  m.def("analyze_jacobian", [](const py::handle& J, double tol) { return analyzeJacobian(matrixArg(J, "J"), tol); },
        py::arg("J"), py::arg("relative_tolerance") = 1e-8);

  py::class_<SingularityFactor>(m, "SingularityFactor",
                                "One singularity factor s_i(q) (eqs. 27-28): a closed form, or the signed sigma_min of J.")
      .def_readonly("name", &SingularityFactor::name)
      .def_readonly("meaning", &SingularityFactor::meaning)
      .def_readonly("value", &SingularityFactor::value)
      .def_readonly("eta", &SingularityFactor::eta, "Neighbourhood half-width (eq. 28).")
      .def_property_readonly("gradient", [](const SingularityFactor& f) { return toNumpy(f.gradient); })
      .def_property_readonly("inside", &SingularityFactor::inside, "|value| <= eta");
  py::class_<SingularityFactors>(m, "SingularityFactors", "The singularity factors at one q and the task they belong to.")
      .def_readonly("factors", &SingularityFactors::factors)
      .def_readonly("constant", &SingularityFactors::constant,
                    "det J = constant * product of the closed-form factors' values (of sigma_min alone where there\n"
                    "is no closed form); 0 for a redundant J.")
      .def_readonly("task", &SingularityFactors::task)
      .def_property_readonly("u", [](const SingularityFactors& f) -> py::object {
             return f.u.size() ? py::object(toNumpy(f.u)) : py::object(py::none());
           }, "With sigma_min: the task direction of its singular pair (sigma_min = u^T J v); else None.")
      .def_property_readonly("v", [](const SingularityFactors& f) -> py::object {
             return f.v.size() ? py::object(toNumpy(f.v)) : py::object(py::none());
           }, "With sigma_min: the joint direction of its singular pair; else None.")
      .def("__getitem__", [](const SingularityFactors& s, const std::string& name) {
             for (const auto& f : s.factors)
               if (f.name == name) return f;
             throw py::key_error("no singularity factor '" + name + "'");
           }, py::arg("name"));
  m.attr("AnalyticSingularities") = m.attr("SingularityFactors");  // the name before numeric factors
  model_cls.attr("singularity_factors") = py::cpp_function(
      [](const PyModel& pm, const py::handle& q, double eta, int point, const py::object& previous) -> py::object {
        if (!(eta > 0) || !std::isfinite(eta)) throw BadInput("singularity_factors: eta must be finite and > 0");
        std::shared_ptr<const SingularityModel> s;
        try {
          s = findSingularities(pm.model.robot(), pm.model.point(pointArg(pm.model, point)));
        } catch (const Unsupported&) {
          return py::none();
        }
        if (!s) return py::none();  // more task rows than coordinates, no closed form
        const Eigen::VectorXd qv = qArg(pm.model, q);
        if (previous.is_none()) return py::cast(s->evaluate(qv, eta));
        if (!py::isinstance<SingularityFactors>(previous))
          throw BadInput("singularity_factors: previous must be the SingularityFactors of an earlier call, or None");
        return py::cast(s->follow(qv, eta, previous.cast<const SingularityFactors&>()));
      },
      py::name("singularity_factors"), py::is_method(model_cls), py::arg("q"), py::arg("eta") = 0.05, py::kw_only(),
      py::arg("point") = 0, py::arg("previous") = py::none(),
      "The singularity factors at q (eqs. 27-28): the closed forms where the robot has one for this\n"
      "point's task (the shipped PUMA 560, Stanford arm, planar 2R, Panda wrist point, found by\n"
      "structure, not by name), then 'sigma_min', the smallest singular value of J, signed, with its\n"
      "analytic gradient, for any robot. For a redundant J, pass the factors of the previous point of a\n"
      "path as `previous` to keep sigma_min's sign continuous (it changes sign where the path crosses).\n"
      "None where neither exists (a floating base or mimic joints without a closed form).");

  m.def("internal_wrenches",
        [](const py::handle& grasps, const py::handle& P, const py::handle& pairs, const std::string& task) {
          return toList(internalWrenches(pointListArg(grasps, "grasp_points"), vector3Arg(P, "P"), pairsArg(pairs, "pairs"), taskText(task)));
        },
        py::arg("grasp_points"), py::arg("P"), py::arg("pairs"), py::arg("task") = "full",
        "The wrenches at P (task rows) of tension pairs [(i, j, tension)] between grasp points (N x 3).");
  py::class_<VirtualLinkage>(m, "VirtualLinkage", "Internal forces between grasps (Williams & Khatib, the paper's ref. 27).")
      .def(py::init([](const py::handle& grasps, const py::handle& P, const std::string& task) {
             return VirtualLinkage(pointListArg(grasps, "grasp_points"), vector3Arg(P, "P"), taskText(task));
           }), py::arg("grasp_points"), py::arg("P"), py::arg("task") = "full")
      .def_property_readonly("grasps", &VirtualLinkage::grasps)
      .def_property_readonly("members", &VirtualLinkage::members)
      .def("member", &VirtualLinkage::member, py::arg("i"), py::arg("j"))
      .def("member_pair", [](const VirtualLinkage& v, size_t k) {
             if (k >= v.members()) throw BadInput("member_pair: index " + std::to_string(k) + " >= " + std::to_string(v.members()));
             const SqueezePair& p = v.memberPair(k);
             return py::make_tuple(p.i, p.j);
           }, py::arg("k"))
      .def("tensions", [](const VirtualLinkage& v, const py::handle& F) { return toNumpy(v.tensions(wrenchListArg(F, "F"))); }, py::arg("F"),
           "The member tensions carried by distributed wrenches F (one per grasp, at P, task rows).")
      .def("set_tensions", [](const VirtualLinkage& v, const py::handle& F, const py::handle& commanded) {
             std::vector<Eigen::VectorXd> f = wrenchListArg(F, "F");
             v.setTensions(f, pairsArg(commanded, "commanded"));
             return toList(f);
           }, py::arg("F"), py::arg("commanded"), "F with tension pairs added so the commanded members carry the commanded tensions.");
  m.def("minimum_effort_distribution",
        [](const py::handle& J, const py::handle& F_total, const py::object& linkage, const py::handle& commanded) {
          std::vector<Eigen::MatrixXd> Js;
          for (const py::handle h : py::iter(J)) Js.push_back(matrixArg(h, "J"));
          const Eigen::VectorXd F = vectorArg(F_total, "F_total");
          if (Js.size() < 2) throw BadInput("J: expected the Jacobians of two or more arms");
          for (size_t i = 0; i < Js.size(); ++i)
            if (Js[i].rows() != F.size())
              throw BadInput("J[" + std::to_string(i) + "] has " + std::to_string(Js[i].rows()) + " rows, F_total " +
                             std::to_string(F.size()) + " entries");
          if (linkage.is_none()) return toList(minimumEffortDistribution(Js, F));
          return toList(minimumEffortDistribution(Js, F, castArg<const VirtualLinkage&>(linkage, "linkage"), pairsArg(commanded, "commanded")));
        },
        py::arg("J"), py::arg("F_total"), py::arg("linkage") = py::none(), py::arg("commanded") = py::list(),
        "F_i minimizing sum |J_i^T F_i|^2 with sum F_i = F_total (eq. 37), optionally with commanded tensions.");
}

}  // namespace opspace::python

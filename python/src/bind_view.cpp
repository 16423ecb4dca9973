// The 3-D viewer from Python (docs/viewer.md): the page `opspace view` writes, as a string;
// opspace.view / opspace.view_run (python/opspace/_view.py) wrap it for Jupyter.
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include <opspace/errors.hpp>
#include <opspace/studies/view/scene.hpp>

#include "bind.hpp"
#include "convert.hpp"

namespace opspace::python {
namespace {

studies::SceneOptions sceneOptions(const std::vector<std::string>& package_paths, bool frames, double scale,
                                   double rotational_scale, bool rotational, double eta, int width, int height) {
  studies::SceneOptions o;
  o.package_paths = package_paths;
  o.joint_frames = frames;
  o.translational_scale = finiteArg(scale, "ellipsoid_scale");
  o.rotational_scale = finiteArg(rotational_scale, "rotational_scale");
  o.rotational = rotational;
  o.eta = finiteArg(eta, "eta");
  o.width = width;
  o.height = height;
  studies::validate(o);
  return o;
}

}  // namespace

void bindView(py::module_& m) {
  m.def(
      "_view_html",
      [](const PyModel& pm, const py::object& q_obj, bool points, const std::string& title,
         const std::vector<std::string>& package_paths, bool frames, double scale, double rotational_scale,
         bool rotational, double eta, int width, int height) {
        const Model& model = pm.model;
        if (!model.sharedRobot()) throw Unsupported("view: a Model made by Model.referencing has no shared robot to draw");
        const studies::SceneOptions o =
            sceneOptions(package_paths, frames, scale, rotational_scale, rotational, eta, width, height);
        const Eigen::VectorXd q = vectorArg(q_obj, "q", model.nq());
        studies::RobotScene scene(model.sharedRobot(), o);
        scene.addConfiguration(q, points ? model.points() : std::vector<OperationalPoint>{});
        const std::string t = title.empty() ? model.name() : title;
        return py::make_tuple(studies::viewerPage({scene.json(t, "", model.name())}, t), scene.notices());
      },
      py::arg("model"), py::arg("q"), py::arg("points"), py::arg("title"), py::arg("package_paths"), py::arg("frames"),
      py::arg("ellipsoid_scale"), py::arg("rotational_scale"), py::arg("rotational"), py::arg("eta"), py::arg("width"),
      py::arg("height"));
  m.def(
      "_view_run_html",
      [](const std::string& folder, const std::vector<std::string>& package_paths, bool frames, double scale,
         double rotational_scale, bool rotational, double eta, int width, int height, int max_frames) {
        const studies::SceneOptions o =
            sceneOptions(package_paths, frames, scale, rotational_scale, rotational, eta, width, height);
        std::string j;
        {
          py::gil_scoped_release release;
          j = studies::runScene(folder, o, max_frames);
        }
        const nlohmann::json parsed = nlohmann::json::parse(j);
        return py::make_tuple(studies::viewerPage({j}, parsed.value("title", "run")),
                              parsed["notices"].get<std::vector<std::string>>());
      },
      py::arg("folder"), py::arg("package_paths"), py::arg("frames"), py::arg("ellipsoid_scale"),
      py::arg("rotational_scale"), py::arg("rotational"), py::arg("eta"), py::arg("width"), py::arg("height"),
      py::arg("max_frames"));
}

}  // namespace opspace::python

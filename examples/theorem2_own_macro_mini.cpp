// Theorem 2 (paper section 6, eq. 29) on a macro/mini system you compose yourself: a mini
// manipulator mounted on a link of a macro manipulator. The effective inertia at the mini's
// tip is never larger than the mini's alone: lambda_k(Lambda) <= lambda_k(Lambda_mini).
//
//   theorem2_own_macro_mini [MACRO.urdf MOUNT_LINK MINI.urdf MINI_TIP]
//
// Without arguments: the shipped planar 3R macro with the planar 3R mini on its last link.
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>

#include <opspace/analysis/reduced_effective_inertia.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/opspace.hpp>

namespace {
std::string readFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw opspace::BadInput(path + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

int main(int argc, char** argv) {
  try {
    const auto models = opspace::dataDirectory() / "systems/models";
    std::string macro = (models / "macro_planar_3r.urdf").string(), mount = "tip";
    std::string mini = (models / "mini_planar_3r.urdf").string(), tip = "tip";
    if (argc == 5) macro = argv[1], mount = argv[2], mini = argv[3], tip = argv[4];

    opspace::MacroMiniSpec spec;
    spec.macro_urdf_xml = readFile(macro), spec.macro_source = macro;
    spec.mini_urdf_xml = readFile(mini), spec.mini_source = mini;
    spec.mount_link = mount;
    const opspace::MacroMiniSystem sys = opspace::composeMacroMini(spec);

    opspace::OperationalPoint point;
    point.link = std::string(opspace::MacroMiniSystem::kMiniPrefix) + tip;
    point.task = opspace::TaskSelection::planar();  // (x, y, theta_z): a planar system
    const opspace::Model model = opspace::Model::fromUrdfString(sys.urdf_xml, "macro/mini", {point});
    const opspace::CoordinatePartition parts = opspace::partitionCoordinates(model.robot());
    opspace::Data data(model);

    std::mt19937 rng(2026);
    std::uniform_real_distribution<double> angle(-2.5, 2.5);
    int holds = 0, tested = 0;
    double smallest_margin = 1.0;
    for (int s = 0; s < 200; ++s) {
      Eigen::VectorXd q(model.nq());
      for (Eigen::Index i = 0; i < q.size(); ++i) q(i) = angle(rng);
      opspace::compute(model, data, q, Eigen::VectorXd::Zero(model.nv()));
      const opspace::OperationalSpaceModel& r = data.result(0);
      const opspace::ReducedInertiaCheck c = opspace::checkReducedInertia(r.joint.A, r.task.J, parts.macro, parts.mini);
      if (c.mini_singular) continue;
      ++tested;
      holds += c.holds ? 1 : 0;
      smallest_margin = std::min(smallest_margin, c.worst_margin);
    }
    std::cout << "Theorem 2 on " << macro << " + " << mini << " (" << parts.macro.size() << " + " << parts.mini.size()
              << " joints, route " << model.describeRoute() << "):\n  holds at " << holds << " of " << tested
              << " random configurations; smallest relative margin " << smallest_margin << "\n";
    return holds == tested ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "theorem2_own_macro_mini: " << e.what() << "\n";
    return opspace::exitCode(e);
  }
}

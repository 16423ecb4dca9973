// Load a URDF and print the operational-space quantities at one configuration: Lambda (the
// task-space inertia), mu (centrifugal and Coriolis forces), p (gravity forces) of eqs. 17-24.
//
//   lambda_at_configuration [URDF TIP_LINK [q1,q2,...]]
//
// Without arguments: the shipped Panda (share/opspace/systems/models/panda.urdf), its flange
// panda_link8, at the registry's nominal configuration, with a joint speed of 0.5 rad/s each.
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>

#include <opspace/opspace.hpp>

int main(int argc, char** argv) {
  try {
    std::string urdf = (opspace::dataDirectory() / "systems/models/panda.urdf").string();
    std::string tip = "panda_link8";
    if (argc >= 3) urdf = argv[1], tip = argv[2];
    opspace::OperationalPoint point;
    point.link = tip;
    point.p_L = Eigen::Vector3d(0, 0, argc >= 3 ? 0.0 : 0.1);  // 10 cm beyond the Panda's flange
    point.task = opspace::TaskSelection::full();                // [v; w]: 6 rows
    const opspace::Model model = opspace::Model::fromUrdfFile(urdf, {point});
    opspace::Data data(model);

    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
    if (argc >= 4) {
      std::stringstream list(argv[3]);
      std::string item;
      for (int i = 0; std::getline(list, item, ','); ++i) {
        if (i >= q.size()) throw opspace::BadInput("q has more than " + std::to_string(q.size()) + " entries");
        q(i) = std::stod(item);
      }
    } else if (argc < 3) {
      q << 0, -0.785, 0, -2.356, 0, 1.571, 0.785;
    }
    const Eigen::VectorXd qdot = Eigen::VectorXd::Constant(model.nv(), 0.5);
    opspace::compute(model, data, q, qdot);
    const opspace::OperationalSpaceModel& r = data.result(0);

    const Eigen::IOFormat fmt(6, 0, "  ", "\n", "    ", "");
    std::cout << std::setprecision(6) << model.name() << ", point on " << tip << ", route " << model.describeRoute()
              << "\nq = " << q.transpose() << "\n";
    if (r.singular) {
      std::cout << "singular: Lambda^-1 has rank " << r.rank << " of " << r.Lambda_inv.rows() << "\n";
      return 0;
    }
    std::cout << "Lambda (eq. 17), rows [v; w]:\n" << r.Lambda->format(fmt) << "\n"
              << "mu (eq. 23): " << r.mu->transpose() << "\n"
              << "p  (eq. 24): " << r.p->transpose() << "\n"
              << "cond(Lambda^-1) = " << r.cond_Lambda_inv << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "lambda_at_configuration: " << e.what() << "\n";
    return opspace::exitCode(e);
  }
}

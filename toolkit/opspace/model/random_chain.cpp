#include <opspace/model/random_chain.hpp>
#include <opspace/errors.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace opspace {

std::string randomChainUrdf(int n, std::mt19937& rng, const RandomChainOptions& options, const std::string& name) {
  if (n < 1) throw BadInput("random chain: n must be at least 1, got " + std::to_string(n));
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  auto triple = [&](double lo, double hi) {
    const double a = uniform(lo, hi), b = uniform(lo, hi), c = uniform(lo, hi);
    return num(a) + " " + num(b) + " " + num(c);
  };
  auto inertial = [&]() {
    const double a = uniform(0.01, 0.1), b = uniform(0.01, 0.1), c = uniform(std::abs(a - b) + 1e-3, a + b - 1e-3);
    const double yaw = uniform(-3, 3), pitch = uniform(-3, 3), roll = uniform(-3, 3);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    const Eigen::Matrix3d I = R * Eigen::Vector3d(a, b, c).asDiagonal() * R.transpose();
    const double mass = uniform(0.2, 3.0);
    return "<inertial><origin xyz=\"" + triple(-0.2, 0.2) + "\" rpy=\"0 0 0\"/><mass value=\"" + num(mass) + "\"/><inertia ixx=\"" +
           num(I(0, 0)) + "\" ixy=\"" + num(I(0, 1)) + "\" ixz=\"" + num(I(0, 2)) + "\" iyy=\"" + num(I(1, 1)) + "\" iyz=\"" +
           num(I(1, 2)) + "\" izz=\"" + num(I(2, 2)) + "\"/></inertial>";
  };
  auto link = [](const std::string& link_name, const std::string& body) { return "<link name=\"" + link_name + "\">" + body + "</link>\n"; };
  auto joint = [&](const std::string& joint_name, const std::string& type, const std::string& parent, const std::string& child,
                   double offset) {
    std::string s = "<joint name=\"" + joint_name + "\" type=\"" + type + "\"><parent link=\"" + parent + "\"/><child link=\"" + child +
                    "\"/><origin xyz=\"" + triple(-offset, offset) + "\" rpy=\"" + triple(-3, 3) + "\"/>";
    if (type != "fixed") {
      Eigen::Vector3d axis(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      while (axis.norm() < 1e-3) axis = Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1));
      axis.normalize();
      s += "<axis xyz=\"" + num(axis(0)) + " " + num(axis(1)) + " " + num(axis(2)) + "\"/>";
    }
    if (type == "revolute" || type == "prismatic") s += "<limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/>";
    return s + "</joint>\n";
  };
  std::string body = link("base", "");
  std::string parent = "base";
  std::vector<std::string> moving;  // the links that carry each joint's body (a tree's parents)
  for (int k = 1; k <= n; ++k) {
    if (options.branch_chance > 0 && k > 1 && uniform(0, 1) < options.branch_chance)
      parent = moving[std::uniform_int_distribution<size_t>(0, moving.size() - 1)(rng)];
    const double kind = uniform(0, 1);
    const double revolute_share = (1.0 - options.prismatic_fraction) / 2.0;
    const std::string type = kind < revolute_share ? "revolute" : kind < 2 * revolute_share ? "continuous" : "prismatic";
    const std::string child = "l" + std::to_string(k);
    body += link(child, inertial());
    body += joint("j" + std::to_string(k), type, parent, child, options.joint_offset);
    parent = child;
    moving.push_back(child);
    if (uniform(0, 1) < options.fixed_link_chance) {
      const std::string f = "f" + std::to_string(k);
      body += link(f, inertial());
      body += joint("jf" + std::to_string(k), "fixed", parent, f, 0.2);
      parent = f;
    }
  }
  body += link("tip", "");
  body += joint("tip_joint", "fixed", parent, "tip", 0.2);
  if (options.branch_chance > 0) {
    body += link("tip_b", "");
    body += joint("tip_b_joint", "fixed", moving[std::uniform_int_distribution<size_t>(0, moving.size() - 1)(rng)], "tip_b", 0.2);
  }
  return "<?xml version=\"1.0\"?>\n<robot name=\"" + name + "\">\n" + body + "</robot>\n";
}

}  // namespace opspace

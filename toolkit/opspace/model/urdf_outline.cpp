#include <opspace/model/detail/urdf_outline.hpp>

#include <tinyxml2.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <set>
#include <sstream>

namespace opspace {
namespace {

// Physical scale (docs/reliability.md "Input"): beyond these a description is not a robot, and
// the products the dynamics forms (m r^2, shifted inertias, normalised axes) lose every digit
// or overflow.
constexpr double kMaxLength = 1e4;      // m: joint origins and centres of mass
constexpr double kMaxMass = 1e12;       // kg
constexpr double kMaxInertia = 1e16;    // kg m^2, each tensor entry
constexpr double kMaxAxisComponent = 1e6;

std::string sci(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

const std::set<std::string> kJointTypes = {"revolute", "continuous", "prismatic",
                                           "fixed",    "floating",   "planar"};

std::string describe(const tinyxml2::XMLElement* e) {
  std::string s = "<";
  s += e->Name();
  if (const char* n = e->Attribute("name")) s += std::string(" name=\"") + n + "\"";
  if (const char* l = e->Attribute("link")) s += std::string(" link=\"") + l + "\"";
  s += ">";
  return s;
}

class Checker {
 public:
  Checker(std::string source, std::vector<ModelWarning>* warnings)
      : source_(std::move(source)), warnings_(warnings) {}

  [[noreturn]] void fail(const tinyxml2::XMLElement* e, const std::string& problem) const {
    throw ModelError(source_, e ? e->GetLineNum() : 0, e ? describe(e) : "", problem);
  }
  void warn(const tinyxml2::XMLElement* e, const std::string& problem) const {
    if (warnings_) warnings_->push_back({source_, e->GetLineNum(), describe(e), problem, ""});
  }

  /// Parses "a b c" with exactly n finite numbers.
  std::vector<double> numbers(const tinyxml2::XMLElement* e, const char* attr, int n,
                              bool required) const {
    const char* text = e->Attribute(attr);
    if (!text) {
      if (required) fail(e, std::string("missing attribute '") + attr + "'");
      return {};
    }
    std::istringstream in(text);
    std::vector<double> v;
    std::string tok;
    while (in >> tok) {
      char* end = nullptr;
      const double x = std::strtod(tok.c_str(), &end);
      if (end == tok.c_str() || *end != '\0')
        fail(e, std::string("attribute '") + attr + "': '" + tok + "' is not a number");
      if (!std::isfinite(x))
        fail(e, std::string("attribute '") + attr + "': '" + tok + "' is not finite");
      v.push_back(x);
    }
    if (static_cast<int>(v.size()) != n)
      fail(e, std::string("attribute '") + attr + "' needs " + std::to_string(n) +
                  " numbers, got " + std::to_string(v.size()));
    return v;
  }

  /// numbers() whose magnitudes are at most `bound` (in `unit`).
  std::vector<double> bounded(const tinyxml2::XMLElement* e, const char* attr, int n, bool required,
                              double bound, const char* what, const char* unit) const {
    auto v = numbers(e, attr, n, required);
    for (double x : v)
      if (std::abs(x) > bound)
        fail(e, std::string("attribute '") + attr + "': " + what + " " + sci(x) + " is beyond the physical scale opspace accepts (|value| <= " +
                    sci(bound) + unit + ")");
    return v;
  }

  double number(const tinyxml2::XMLElement* e, const char* attr, bool required,
                double fallback = 0.0) const {
    auto v = numbers(e, attr, 1, required);
    return v.empty() ? fallback : v[0];
  }

  /// Checks a link's <inertial> and returns its mass and trace of inertia (0, 0 without one).
  /// `welded_mass`: whether a child welded to it by fixed joints carries mass, so a missing
  /// <inertial> is the common "inertia on a welded child" pattern, not a massless link.
  std::pair<double, double> checkInertial(const tinyxml2::XMLElement* link, bool moving,
                                          bool welded_mass) const {
    const tinyxml2::XMLElement* inertial = link->FirstChildElement("inertial");
    if (!inertial) {
      if (moving && !welded_mass) warn(link, "moving link has no <inertial> (no mass)");
      return {0.0, 0.0};
    }
    if (const auto* o = inertial->FirstChildElement("origin")) {
      bounded(o, "xyz", 3, false, kMaxLength, "centre of mass offset", " m");
      numbers(o, "rpy", 3, false);
    }
    const auto* m = inertial->FirstChildElement("mass");
    if (!m) fail(inertial, "missing <mass>");
    const double mass = bounded(m, "value", 1, true, kMaxMass, "mass", " kg")[0];
    if (mass < 0) fail(m, "negative mass " + sci(mass));
    const auto* in = inertial->FirstChildElement("inertia");
    if (!in) fail(inertial, "missing <inertia>");
    const char* names[6] = {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"};
    double c[6];
    for (int i = 0; i < 6; ++i) c[i] = bounded(in, names[i], 1, true, kMaxInertia, "inertia entry", " kg m^2")[0];
    Eigen::Matrix3d I;
    I << c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5];
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    const double scale = std::max(I.trace(), 1e-300);
    const double tol = 64 * std::numeric_limits<double>::epsilon() * scale;
    if (ev(0) < -tol) {
      std::ostringstream s;
      s << "inertia is not positive semi-definite (eigenvalues " << ev(0) << ", " << ev(1) << ", "
        << ev(2) << ")";
      fail(in, s.str());
    }
    if (mass == 0 && moving && !welded_mass) warn(link, "moving link has zero mass");
    if (mass > 0 && ev(0) <= tol)
      warn(in, "inertia is only semi-definite (a point or a line); A may be singular");
    // Principal moments must satisfy the triangle inequality for a real body.
    double shift = 0;
    nearestPhysicalInertia(I, &shift);
    if (shift > 0) {
      std::ostringstream s;
      s << "principal moments " << ev(0) << ", " << ev(1) << ", " << ev(2)
        << " break the triangle inequality; Simbody cannot represent that, so the model uses "
           "the nearest physical tensor (moments moved by "
        << shift << " kg m^2)";
      warn(in, s.str());
      if (warnings_) warnings_->back().link = link->Attribute("name") ? link->Attribute("name") : "";
    }
    return {mass, I.trace()};
  }

 private:
  std::string source_;
  std::vector<ModelWarning>* warnings_;
};

}  // namespace

Eigen::Matrix3d nearestPhysicalInertia(const Eigen::Matrix3d& I, double* shift) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
  Eigen::Vector3d e = eig.eigenvalues();  // ascending
  const double slack = 64 * std::numeric_limits<double>::epsilon() * std::max(e.sum(), 1e-300);
  const double d = (e(2) - e(0) - e(1)) / 3.0;
  if (shift) *shift = d > slack ? d : 0.0;
  if (d <= slack) return I;
  e += Eigen::Vector3d(d, d, -d);
  return eig.eigenvectors() * e.asDiagonal() * eig.eigenvectors().transpose();
}

UrdfOutline outlineUrdf(const std::string& xml, const std::string& source,
                        std::vector<ModelWarning>* warnings) {
  Checker check(source, warnings);
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.c_str(), xml.size()) != tinyxml2::XML_SUCCESS) {
    throw ModelError(source, doc.ErrorLineNum(), "", std::string("malformed XML: ") +
                                                         (doc.ErrorStr() ? doc.ErrorStr() : ""));
  }
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw ModelError(source, 0, "", "no <robot> element at the top of the document");

  UrdfOutline out;
  std::map<std::string, const tinyxml2::XMLElement*> links;
  for (const auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    const char* name = l->Attribute("name");
    if (!name || !*name) check.fail(l, "link without a name");
    if (links.count(name)) check.fail(l, std::string("duplicate link name '") + name + "'");
    links[name] = l;
    out.link_line[name] = l->GetLineNum();
  }
  if (links.empty()) {
    const bool xacro = source.size() >= 6 && source.compare(source.size() - 6, 6, ".xacro") == 0;
    bool macros = false;
    for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e && !macros; e = e->NextSiblingElement())
      macros = std::string(e->Name()).rfind("xacro:", 0) == 0;
    check.fail(robot, xacro || macros ? "robot has no <link>: this is a xacro file (macros, not links); expand it first "
                                        "with ROS's xacro tool (xacro FILE.xacro > FILE.urdf) and load the result"
                                      : "robot has no <link>");
  }

  struct JointEdge {
    const tinyxml2::XMLElement* e;
    std::string type, parent, child;
  };
  std::map<std::string, JointEdge> joints;
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    if (!name || !*name) check.fail(j, "joint without a name");
    if (joints.count(name)) check.fail(j, std::string("duplicate joint name '") + name + "'");
    const char* type = j->Attribute("type");
    if (!type) check.fail(j, "missing attribute 'type'");
    if (!kJointTypes.count(type))
      check.fail(j, std::string("unknown joint type '") + type +
                        "' (expected revolute, continuous, prismatic, fixed, floating or planar)");
    const auto* p = j->FirstChildElement("parent");
    const auto* c = j->FirstChildElement("child");
    if (!p || !p->Attribute("link")) check.fail(j, "missing <parent link=...>");
    if (!c || !c->Attribute("link")) check.fail(j, "missing <child link=...>");
    const std::string parent = p->Attribute("link"), child = c->Attribute("link");
    if (!links.count(parent)) check.fail(p, "parent link '" + parent + "' is not defined");
    if (!links.count(child)) check.fail(c, "child link '" + child + "' is not defined");
    if (parent == child) check.fail(j, "joint connects link '" + parent + "' to itself");
    if (parent_joint_of.count(child))
      check.fail(j, "link '" + child + "' already has parent joint '" + parent_joint_of[child] +
                        "' (a link may have one parent; closed loops are not URDF)");
    parent_joint_of[child] = name;
    if (const auto* o = j->FirstChildElement("origin")) {
      check.bounded(o, "xyz", 3, false, kMaxLength, "joint origin offset", " m");
      check.numbers(o, "rpy", 3, false);
    }
    const std::string t = type;
    if (t == "revolute" || t == "continuous" || t == "prismatic" || t == "planar") {
      if (const auto* a = j->FirstChildElement("axis")) {
        auto v = check.bounded(a, "xyz", 3, true, kMaxAxisComponent, "axis component", "; an axis is a direction, write it with components of order 1");
        if (std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) < 1e-12)
          check.fail(a, "axis is the zero vector");
      }
    }
    if (t == "revolute" || t == "prismatic") {
      const auto* lim = j->FirstChildElement("limit");
      if (!lim) check.fail(j, "a " + t + " joint needs a <limit> element");
      const double lo = check.number(lim, "lower", false, 0.0);
      const double hi = check.number(lim, "upper", false, 0.0);
      if (lo > hi) check.fail(lim, "lower limit is above the upper limit");
      check.number(lim, "effort", true);    // required by the URDF specification
      check.number(lim, "velocity", true);
    }
    joints[name] = {j, t, parent, child};
    out.joint_order.push_back(name);
    out.joint_line[name] = j->GetLineNum();
  }

  // Mimic targets must exist, be single-DOF, and not form chains of mimics.
  for (const auto& [name, edge] : joints) {
    const auto* m = edge.e->FirstChildElement("mimic");
    if (!m) continue;
    if (edge.type == "fixed") {  // found in published descriptions; other URDF tools accept it
      check.warn(m, "<mimic> on fixed joint '" + name + "' is ignored (a fixed joint has no coordinate to couple)");
      continue;
    }
    if (edge.type != "revolute" && edge.type != "continuous" && edge.type != "prismatic")
      check.fail(m, "only revolute, continuous and prismatic joints can mimic");
    const char* target = m->Attribute("joint");
    if (!target) check.fail(m, "missing attribute 'joint'");
    auto it = joints.find(target);
    if (it == joints.end()) check.fail(m, std::string("mimics unknown joint '") + target + "'");
    const std::string& tt = it->second.type;
    if (tt != "revolute" && tt != "continuous" && tt != "prismatic")
      check.fail(m, std::string("mimics joint '") + target + "' which is not single-DOF");
    if (it->second.e->FirstChildElement("mimic"))
      check.fail(m, std::string("mimics joint '") + target + "' which is itself a mimic");
    check.number(m, "multiplier", false);
    check.number(m, "offset", false);
  }

  // Tree: one root, everything reachable, no cycles.
  std::vector<std::string> roots;
  for (const auto& [name, l] : links)
    if (!parent_joint_of.count(name)) roots.push_back(name);
  if (roots.empty())
    check.fail(robot, "no root link: every link has a parent joint, so the joints form a cycle");
  if (roots.size() > 1) {
    std::string list;
    for (const auto& r : roots) list += (list.empty() ? "'" : ", '") + r + "'";
    check.fail(robot, "several root links (" + list + "); connect them into one tree");
  }
  out.root_link = roots.front();
  for (const auto& [name, l] : links) {
    std::set<std::string> seen;
    std::string cur = name;
    while (parent_joint_of.count(cur)) {
      if (!seen.insert(cur).second)
        check.fail(l, "link '" + name + "' lies on a cycle of joints");
      cur = joints[parent_joint_of[cur]].parent;
    }
  }

  // Mass is expected on links carried by a movable joint (a massless tool flange welded to
  // its parent is normal and is not reported, and neither is a link whose mass sits in a child
  // welded to it).
  std::map<std::string, std::vector<std::string>> children;  // link -> child links
  for (const auto& [name, edge] : joints) children[edge.parent].push_back(edge.child);
  auto fixedParent = [&](const std::string& link) {
    const auto it = parent_joint_of.find(link);
    return it != parent_joint_of.end() && joints[it->second].type == "fixed";
  };
  std::map<std::string, std::pair<double, double>> own;  // link -> (mass, trace of inertia)
  for (const auto& [name, l] : links) {
    const auto it = parent_joint_of.find(name);
    const bool moving = it != parent_joint_of.end() && joints[it->second].type != "fixed";
    bool welded_mass = false;
    std::vector<std::string> stack = children[name];
    while (!stack.empty() && !welded_mass) {
      const std::string c = stack.back();
      stack.pop_back();
      if (!fixedParent(c)) continue;
      const auto* ci = links[c]->FirstChildElement("inertial");
      const auto* cm = ci ? ci->FirstChildElement("mass") : nullptr;
      double cmass = 0;
      if (cm && cm->QueryDoubleAttribute("value", &cmass) == tinyxml2::XML_SUCCESS && cmass > 0)
        welded_mass = true;
      for (const auto& g : children[c]) stack.push_back(g);
    }
    own[name] = check.checkInertial(l, moving, welded_mass);
  }
  // A movable joint that carries no mass and no inertia at all makes A singular at every
  // configuration: that is a description error, named where it is, not a failure later.
  for (const auto& [name, edge] : joints) {
    if (edge.type == "fixed" || edge.e->FirstChildElement("mimic")) continue;  // no DOF of its own
    double mass = 0, trace = 0;
    std::vector<std::string> carried, stack{edge.child};
    // A joint that others mimic moves their subtrees too (a gripper's driver and its fingers).
    for (const auto& [other, oedge] : joints)
      if (const auto* m = oedge.e->FirstChildElement("mimic");
          m && oedge.type != "fixed" && m->Attribute("joint") && name == m->Attribute("joint"))
        stack.push_back(oedge.child);
    while (!stack.empty()) {
      const std::string c = stack.back();
      stack.pop_back();
      carried.push_back(c);
      mass += own[c].first;
      trace += own[c].second;
      for (const auto& g : children[c]) stack.push_back(g);
    }
    if (mass == 0 && trace == 0) {
      std::string list;
      for (const auto& c : carried) list += (list.empty() ? "'" : ", '") + c + "'";
      check.fail(edge.e, "joint '" + name + "' moves only massless links (" + list +
                             "), so the joint-space inertia A is singular at every configuration; "
                             "give one of them an <inertial> with mass");
    }
  }
  return out;
}

}  // namespace opspace

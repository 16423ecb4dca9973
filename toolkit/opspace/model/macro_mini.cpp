#include <opspace/model/macro_mini.hpp>
#include <opspace/errors.hpp>

#include <Eigen/LU>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include <tinyxml2.h>

#include <opspace/model/detail/urdf_compose.hpp>

namespace opspace {

MacroMiniSpec splitMacroMini(const std::string& urdf_xml, const std::string& mini_first_joint, const std::string& source) {
  (void)RobotModel::fromUrdfString(urdf_xml, source);  // the whole description first: its errors name their line
  tinyxml2::XMLDocument in;
  if (in.Parse(urdf_xml.c_str(), urdf_xml.size()) != tinyxml2::XML_SUCCESS)
    throw BadInput(source + ": not readable XML (" + std::string(in.ErrorStr()) + ")");
  const tinyxml2::XMLElement* robot = in.FirstChildElement("robot");
  if (!robot) throw BadInput(source + ": no <robot> element");
  auto attr = [](const tinyxml2::XMLElement* e, const char* child, const char* name) -> std::string {
    const tinyxml2::XMLElement* c = child ? e->FirstChildElement(child) : e;
    const char* v = c ? c->Attribute(name) : nullptr;
    return v ? v : "";
  };
  std::map<std::string, std::vector<std::string>> children_of;  // link -> child links
  std::map<std::string, const tinyxml2::XMLElement*> joint_of_child;
  const tinyxml2::XMLElement* split = nullptr;
  std::string joints;
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const std::string name = attr(j, nullptr, "name");
    children_of[attr(j, "parent", "link")].push_back(attr(j, "child", "link"));
    joint_of_child[attr(j, "child", "link")] = j;
    if (name == mini_first_joint) split = j;
    if (attr(j, nullptr, "type") != "fixed") joints += (joints.empty() ? "" : ", ") + name;
  }
  if (!split)
    throw BadInput(source + ": --mini-first-joint: no joint '" + mini_first_joint + "' (moving joints: " + joints + ")");
  if (attr(split, nullptr, "type") == "fixed")
    throw BadInput(source + ": --mini-first-joint: '" + mini_first_joint +
                   "' is a fixed joint; give the mini's first moving joint (moving joints: " + joints + ")");
  const std::string mount_link = attr(split, "parent", "link");
  std::set<std::string> mini_links;
  for (std::vector<std::string> todo{attr(split, "child", "link")}; !todo.empty();) {
    const std::string l = todo.back();
    todo.pop_back();
    if (!mini_links.insert(l).second) continue;
    for (const auto& c : children_of[l]) todo.push_back(c);
  }
  std::set<std::string> mini_joints;
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
    if (mini_links.count(attr(j, "child", "link"))) mini_joints.insert(attr(j, nullptr, "name"));
  std::string root = "mount";
  for (int k = 1; mini_links.count(root); ++k) root = "mount_" + std::to_string(k);

  tinyxml2::XMLDocument macro_doc, mini_doc;
  auto start = [&](tinyxml2::XMLDocument& d, const std::string& suffix) {
    auto* r = d.NewElement("robot");
    r->SetAttribute("name", (attr(robot, nullptr, "name") + suffix).c_str());
    d.InsertEndChild(r);
    return r;
  };
  tinyxml2::XMLElement* macro_robot = start(macro_doc, "_macro");
  tinyxml2::XMLElement* mini_robot = start(mini_doc, "_mini");
  mini_robot->InsertNewChildElement("link")->SetAttribute("name", root.c_str());
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag != "link" && tag != "joint") continue;
    const std::string name = attr(e, nullptr, "name");
    const bool in_mini = tag == "link" ? mini_links.count(name) > 0 : mini_joints.count(name) > 0;
    if (tag == "joint" && attr(e, nullptr, "type") != "fixed")  // (a <mimic> on a fixed joint is ignored)
      if (const std::string m = attr(e, "mimic", "joint"); !m.empty() && mini_joints.count(m) != (in_mini ? 1u : 0u))
        throw BadInput(source + ": joint '" + name + "' mimics '" + m + "' on the other side of the split at '" +
                       mini_first_joint + "'; a macro and a mini move independently");
    auto* copy = e->DeepClone(in_mini ? &mini_doc : &macro_doc)->ToElement();
    if (e == split) copy->FirstChildElement("parent")->SetAttribute("link", root.c_str());
    (in_mini ? mini_robot : macro_robot)->InsertEndChild(copy);
  }
  auto text = [](const tinyxml2::XMLDocument& d) {
    tinyxml2::XMLPrinter printer;
    d.Print(&printer);
    return std::string(printer.CStr());
  };
  MacroMiniSpec spec;
  spec.name = attr(robot, nullptr, "name");
  if (spec.name.empty()) spec.name = "macro_mini";
  spec.macro_urdf_xml = text(macro_doc);
  spec.macro_source = source + " (macro: without the subtree of '" + mini_first_joint + "')";
  spec.mini_urdf_xml = text(mini_doc);
  spec.mini_source = source + " (mini: the subtree of '" + mini_first_joint + "')";
  spec.mount_link = mount_link;
  return spec;
}

MacroMiniSystem composeMacroMini(const MacroMiniSpec& spec) {
  if (!spec.mount_xyz.allFinite() || !spec.mount_R.allFinite() ||
      !(spec.mount_R.transpose() * spec.mount_R).isIdentity(1e-9) || !(spec.mount_R.determinant() > 0))
    throw BadInput(spec.name + ": the mount transform must be a finite rigid transform");
  UrdfComposer composer(spec.name, "");
  MacroMiniSystem sys;
  composer.append(spec.macro_urdf_xml, MacroMiniSystem::kMacroPrefix, spec.macro_source);
  // The mount link must exist in the macro.
  const RobotModel macro = RobotModel::fromUrdfString(spec.macro_urdf_xml, spec.macro_source);
  if (!macro.hasLink(spec.mount_link))
    throw BadInput(spec.macro_source + ": no link '" + spec.mount_link + "' to mount the mini on");
  sys.mount_link = MacroMiniSystem::kMacroPrefix + spec.mount_link;
  sys.mini_root = composer.append(spec.mini_urdf_xml, MacroMiniSystem::kMiniPrefix, spec.mini_source);
  composer.fixedJoint("mini/mount", sys.mount_link, sys.mini_root, spec.mount_xyz, spec.mount_R);
  sys.urdf_xml = composer.str();
  return sys;
}

CoordinatePartition partitionCoordinates(const RobotModel& combined) {
  if (combined.nq() != combined.nv())
    throw BadInput(combined.name() + ": macro/mini partition needs nq == nv (one-coordinate joints)");
  CoordinatePartition p;
  const auto& names = combined.coordinateNames();
  const std::string macro = MacroMiniSystem::kMacroPrefix, mini = MacroMiniSystem::kMiniPrefix;
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].rfind(macro, 0) == 0) p.macro.push_back(static_cast<int>(i));
    else if (names[i].rfind(mini, 0) == 0) p.mini.push_back(static_cast<int>(i));
    else throw BadInput(combined.name() + ": coordinate '" + names[i] + "' is neither macro/ nor mini/");
  }
  if (p.macro.empty()) throw BadInput(combined.name() + ": the macro has no coordinates");
  if (p.mini.empty()) throw BadInput(combined.name() + ": the mini has no coordinates");
  return p;
}

std::string miniAloneUrdf(const MacroMiniSpec& spec, const Eigen::Matrix3d& R_WB, const Eigen::Vector3d& p_WB) {
  const std::string ground = unusedLinkName(spec.mini_urdf_xml, "world");  // a mini whose own root is "world" keeps it
  UrdfComposer composer(spec.name + "_mini_alone", ground);
  const std::string root = composer.append(spec.mini_urdf_xml, "", spec.mini_source);
  composer.fixedJoint("base_weld", ground, root, p_WB, R_WB);
  return composer.str();
}

}  // namespace opspace

#include <cstdio>
#include <opspace/model/detail/urdf_compose.hpp>
#include <opspace/errors.hpp>

#include <tinyxml2.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <stdexcept>

namespace opspace {

UrdfComposer::UrdfComposer(const std::string& robot_name, const std::string& root_link)
    : doc_(std::make_unique<tinyxml2::XMLDocument>()) {
  robot_ = doc_->NewElement("robot");
  robot_->SetAttribute("name", robot_name.c_str());
  doc_->InsertEndChild(robot_);
  if (!root_link.empty()) {
    auto* l = doc_->NewElement("link");
    l->SetAttribute("name", root_link.c_str());
    robot_->InsertEndChild(l);
  }
}

UrdfComposer::~UrdfComposer() = default;

std::string UrdfComposer::append(const std::string& urdf_xml, const std::string& prefix, const std::string& source) {
  tinyxml2::XMLDocument in;
  if (in.Parse(urdf_xml.c_str(), urdf_xml.size()) != tinyxml2::XML_SUCCESS)
    throw BadInput(source + ": not readable XML (" + std::string(in.ErrorStr()) + ")");
  const tinyxml2::XMLElement* robot = in.FirstChildElement("robot");
  if (!robot) throw BadInput(source + ": no <robot> element");
  std::set<std::string> links, children;
  for (const auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
    if (const char* n = l->Attribute("name")) links.insert(n);
  for (const auto* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint"))
    if (const auto* c = j->FirstChildElement("child"); c && c->Attribute("link")) children.insert(c->Attribute("link"));
  std::string root;
  for (const auto& l : links)
    if (!children.count(l)) {
      if (!root.empty()) throw BadInput(source + ": more than one root link ('" + root + "', '" + l + "')");
      root = l;
    }
  if (root.empty()) throw BadInput(source + ": no root link");
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    if (tag != "link" && tag != "joint") continue;
    if (!e->Attribute("name")) throw BadInput(source + ": a <" + tag + "> without a name");
    auto* copy = e->DeepClone(doc_.get())->ToElement();
    copy->SetAttribute("name", (prefix + e->Attribute("name")).c_str());
    if (tag == "joint") {
      for (const char* child : {"parent", "child"})
        if (auto* c = copy->FirstChildElement(child); c && c->Attribute("link"))
          c->SetAttribute("link", (prefix + c->Attribute("link")).c_str());
      if (auto* m = copy->FirstChildElement("mimic"); m && m->Attribute("joint"))
        m->SetAttribute("joint", (prefix + m->Attribute("joint")).c_str());
    }
    robot_->InsertEndChild(copy);
  }
  return prefix + root;
}

std::string unusedLinkName(const std::string& urdf_xml, const std::string& preferred) {
  tinyxml2::XMLDocument in;
  std::set<std::string> links;
  if (in.Parse(urdf_xml.c_str(), urdf_xml.size()) == tinyxml2::XML_SUCCESS)
    if (const tinyxml2::XMLElement* robot = in.FirstChildElement("robot"))
      for (const auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link"))
        if (const char* n = l->Attribute("name")) links.insert(n);
  std::string name = preferred;
  for (int k = 1; links.count(name); ++k) name = preferred + "_" + std::to_string(k);
  return name;
}

void UrdfComposer::freeBox(const std::string& link, double mass, const Eigen::Vector3d& size, const std::string& joint,
                           const std::string& parent, bool planar) {
  auto* obj = doc_->NewElement("link");
  obj->SetAttribute("name", link.c_str());
  auto* inertial = obj->InsertNewChildElement("inertial");
  inertial->InsertNewChildElement("origin")->SetAttribute("xyz", "0 0 0");
  inertial->InsertNewChildElement("mass")->SetAttribute("value", mass);
  const double a = size(0), b = size(1), c = size(2);
  auto* I = inertial->InsertNewChildElement("inertia");
  I->SetAttribute("ixx", mass * (b * b + c * c) / 12);
  I->SetAttribute("iyy", mass * (a * a + c * c) / 12);
  I->SetAttribute("izz", mass * (a * a + b * b) / 12);
  I->SetAttribute("ixy", 0.0);
  I->SetAttribute("ixz", 0.0);
  I->SetAttribute("iyz", 0.0);
  auto* visual = obj->InsertNewChildElement("visual");  // what a viewer draws (docs/viewer.md)
  char dims[96];
  std::snprintf(dims, sizeof dims, "%.17g %.17g %.17g", a, b, c);
  visual->InsertNewChildElement("geometry")->InsertNewChildElement("box")->SetAttribute("size", dims);
  auto* material = visual->InsertNewChildElement("material");
  material->SetAttribute("name", "held_object");
  material->InsertNewChildElement("color")->SetAttribute("rgba", "0.85 0.55 0.2 1");
  robot()->InsertEndChild(obj);
  auto* j = doc_->NewElement("joint");
  j->SetAttribute("name", joint.c_str());
  j->SetAttribute("type", planar ? "planar" : "floating");
  j->InsertNewChildElement("parent")->SetAttribute("link", parent.c_str());
  j->InsertNewChildElement("child")->SetAttribute("link", link.c_str());
  if (planar) j->InsertNewChildElement("axis")->SetAttribute("xyz", "0 0 1");
  robot()->InsertEndChild(j);
}

void UrdfComposer::fixedJoint(const std::string& name, const std::string& parent, const std::string& child,
                              const Eigen::Vector3d& xyz, const Eigen::Matrix3d& R) {
  auto* j = doc_->NewElement("joint");
  j->SetAttribute("name", name.c_str());
  j->SetAttribute("type", "fixed");
  j->InsertNewChildElement("parent")->SetAttribute("link", parent.c_str());
  j->InsertNewChildElement("child")->SetAttribute("link", child.c_str());
  auto* o = j->InsertNewChildElement("origin");
  o->SetAttribute("xyz", urdfNumbers(xyz).c_str());
  o->SetAttribute("rpy", urdfNumbers(urdfRpy(R)).c_str());
  robot_->InsertEndChild(j);
}

tinyxml2::XMLDocument& UrdfComposer::document() { return *doc_; }
tinyxml2::XMLElement* UrdfComposer::robot() { return robot_; }

std::string UrdfComposer::str() const {
  tinyxml2::XMLPrinter printer;
  doc_->Print(&printer);
  return printer.CStr();
}

std::string readUrdfFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw BadInput(path + ": cannot be read");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string urdfNumbers(const Eigen::VectorXd& v) {
  std::ostringstream os;
  os.precision(17);
  for (Eigen::Index i = 0; i < v.size(); ++i) os << (i ? " " : "") << v(i);
  return os.str();
}

Eigen::Vector3d urdfRpy(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::abs(std::cos(pitch)) < 1e-12) return {0.0, pitch, std::atan2(-R(0, 1), R(1, 1))};
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy(2), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy(1), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy(0), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace opspace

#include "support/urdf_text_perturbation.hpp"
#include <opspace/errors.hpp>

#include <tinyxml2.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace opspace::test {

std::string rewriteInertialParameters(const std::string& urdf_xml, const std::string& source,
                                     const InertialPerturbation& p) {
  if (!(p.mass_scale > 0) || !std::isfinite(p.mass_scale))
    throw BadInput(source + ": mass scale must be positive, got " + std::to_string(p.mass_scale));
  if (!(p.payload_mass >= 0) || !std::isfinite(p.payload_mass))
    throw BadInput(source + ": payload mass must be >= 0, got " + std::to_string(p.payload_mass));
  tinyxml2::XMLDocument doc;
  if (doc.Parse(urdf_xml.c_str()) != tinyxml2::XML_SUCCESS)
    throw BadInput(source + ": malformed XML: " + std::string(doc.ErrorStr()));
  tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  if (!robot) throw BadInput(source + ": no <robot> element");
  bool payload_link_found = p.payload_link.empty(), scaled_link_found = p.scaled_link.empty();
  for (auto* link = robot->FirstChildElement("link"); link; link = link->NextSiblingElement("link")) {
    const char* name = link->Attribute("name");
    if (!p.payload_link.empty() && name && p.payload_link == name) payload_link_found = true;
    if (!p.scaled_link.empty()) {
      if (!name || p.scaled_link != name) continue;
      scaled_link_found = true;
    }
    auto* inertial = link->FirstChildElement("inertial");
    if (!inertial) continue;
    if (auto* mass = inertial->FirstChildElement("mass")) mass->SetAttribute("value", mass->DoubleAttribute("value") * p.mass_scale);
    if (auto* I = inertial->FirstChildElement("inertia"))
      for (const char* a : {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"})
        if (I->Attribute(a)) I->SetAttribute(a, I->DoubleAttribute(a) * p.mass_scale);
  }
  if (!payload_link_found) throw BadInput(source + ": payload link '" + p.payload_link + "' does not exist");
  if (!scaled_link_found) throw BadInput(source + ": link '" + p.scaled_link + "' does not exist");
  if (!p.payload_link.empty() && p.payload_mass > 0) {
    // A small solid sphere (radius 1 cm) of the payload mass, welded to the link.
    const double r = 0.01, i = 0.4 * p.payload_mass * r * r;
    std::ostringstream xyz;
    xyz.precision(17);
    xyz << p.payload_point.x() << " " << p.payload_point.y() << " " << p.payload_point.z();
    auto* link = doc.NewElement("link");
    link->SetAttribute("name", "opspace_payload");
    auto* inertial = link->InsertNewChildElement("inertial");
    inertial->InsertNewChildElement("origin")->SetAttribute("xyz", "0 0 0");
    inertial->InsertNewChildElement("mass")->SetAttribute("value", p.payload_mass);
    auto* I = inertial->InsertNewChildElement("inertia");
    for (const char* a : {"ixx", "iyy", "izz"}) I->SetAttribute(a, i);
    for (const char* a : {"ixy", "ixz", "iyz"}) I->SetAttribute(a, 0.0);
    robot->InsertEndChild(link);
    auto* joint = doc.NewElement("joint");
    joint->SetAttribute("name", "opspace_payload_weld");
    joint->SetAttribute("type", "fixed");
    joint->InsertNewChildElement("parent")->SetAttribute("link", p.payload_link.c_str());
    joint->InsertNewChildElement("child")->SetAttribute("link", "opspace_payload");
    joint->InsertNewChildElement("origin")->SetAttribute("xyz", xyz.str().c_str());
    robot->InsertEndChild(joint);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

}  // namespace opspace::test

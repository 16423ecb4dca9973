#pragma once
// Small URDF documents for the tests.

#include <string>

namespace opspace::test {

inline std::string inertialXml(double mass = 1.0, const std::string& xyz = "0 0 0",
                               const std::string& rpy = "0 0 0",
                               const std::string& inertia =
                                   "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.025\"") {
  return "<inertial><origin xyz=\"" + xyz + "\" rpy=\"" + rpy + "\"/><mass value=\"" +
         std::to_string(mass) + "\"/><inertia " + inertia + "/></inertial>";
}

inline std::string linkXml(const std::string& name, const std::string& body = inertialXml()) {
  return "<link name=\"" + name + "\">" + body + "</link>\n";
}

inline std::string jointXml(const std::string& name, const std::string& type,
                            const std::string& parent, const std::string& child,
                            const std::string& xyz = "0 0 0", const std::string& rpy = "0 0 0",
                            const std::string& axis = "0 0 1", const std::string& extra = "") {
  std::string s = "<joint name=\"" + name + "\" type=\"" + type + "\"><parent link=\"" + parent +
                  "\"/><child link=\"" + child + "\"/><origin xyz=\"" + xyz + "\" rpy=\"" + rpy +
                  "\"/>";
  if (type != "fixed" && type != "floating") s += "<axis xyz=\"" + axis + "\"/>";
  if (type == "revolute" || type == "prismatic")
    s += "<limit lower=\"-2\" upper=\"2\" effort=\"10\" velocity=\"1\"/>";
  return s + extra + "</joint>\n";
}

inline std::string robotXml(const std::string& body, const std::string& name = "test_robot") {
  return "<?xml version=\"1.0\"?>\n<robot name=\"" + name + "\">\n" + body + "</robot>\n";
}

/// A spatial 3R arm with offsets, rotated joint frames and a rotated inertial frame.
inline std::string spatialArm3R(const std::string& axis2 = "0 1 0") {
  return robotXml(
      linkXml("base", "") +
      linkXml("l1", inertialXml(2.0, "0.02 0.01 0.15", "0.3 -0.2 0.5",
                                "ixx=\"0.05\" ixy=\"0.002\" ixz=\"-0.001\" iyy=\"0.04\" iyz=\"0.003\" izz=\"0.02\"")) +
      linkXml("l2", inertialXml(1.5, "0.2 0 0.01", "0 0.4 0",
                                "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.03\" iyz=\"0\" izz=\"0.03\"")) +
      linkXml("l3", inertialXml(0.8, "0.15 0.02 0", "0.1 0.2 0.3")) +
      jointXml("j1", "revolute", "base", "l1", "0 0 0.1", "0 0 0.3", "0 0 1") +
      jointXml("j2", "revolute", "l1", "l2", "0.05 0 0.3", "1.2 0 0", axis2) +
      jointXml("j3", "revolute", "l2", "l3", "0.4 0 0", "0 0 0", "0 0 1"));
}

}  // namespace opspace::test

#pragma once
// Composing URDF documents into one (the systems of issues #7 and #8 are built this way and
// then loaded as one Simbody system): copy a robot's links and joints with every name
// prefixed, and join the pieces with fixed joints.

#include <Eigen/Core>
#include <memory>
#include <string>

namespace tinyxml2 {
class XMLDocument;
class XMLElement;
}  // namespace tinyxml2

namespace opspace {

class UrdfComposer {
 public:
  /// A new document <robot name="robot_name"> with an empty root link `root_link` (if not empty).
  explicit UrdfComposer(const std::string& robot_name, const std::string& root_link = "world");
  ~UrdfComposer();
  UrdfComposer(const UrdfComposer&) = delete;
  UrdfComposer& operator=(const UrdfComposer&) = delete;

  /// Appends every <link> and <joint> of the URDF text, names (and parent, child and mimic
  /// references) prefixed. Returns the prefixed name of its root link. Throws
  /// std::invalid_argument naming `source` for unreadable XML or a document without one root.
  std::string append(const std::string& urdf_xml, const std::string& prefix, const std::string& source);
  /// A fixed joint `name` from `parent` to `child` at origin (xyz, R) in the parent's frame.
  void fixedJoint(const std::string& name, const std::string& parent, const std::string& child,
                  const Eigen::Vector3d& xyz, const Eigen::Matrix3d& R);
  /// A uniform box `link` (mass, size a x b x c, centred on its frame) on a joint `joint` from
  /// `parent`: floating, or planar (motion in the parent's x-y plane).
  void freeBox(const std::string& link, double mass, const Eigen::Vector3d& size, const std::string& joint,
               const std::string& parent, bool planar);
  /// For custom elements: the document and its <robot> element.
  tinyxml2::XMLDocument& document();
  tinyxml2::XMLElement* robot();
  std::string str() const;

 private:
  std::unique_ptr<tinyxml2::XMLDocument> doc_;
  tinyxml2::XMLElement* robot_ = nullptr;
};

/// `preferred`, or `preferred_1`, `preferred_2`, ... : the first name no <link> of the URDF text
/// has (a new root for a description whose own root is already called "world", the ROS habit).
std::string unusedLinkName(const std::string& urdf_xml, const std::string& preferred);

/// The URDF text of a file; throws std::invalid_argument naming the path if it cannot be read.
std::string readUrdfFile(const std::string& path);

/// Space-separated numbers with round-trip precision (URDF attribute values).
std::string urdfNumbers(const Eigen::VectorXd& v);
/// URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)) of a rotation matrix.
Eigen::Vector3d urdfRpy(const Eigen::Matrix3d& R);
/// The rotation of URDF rpy angles.
Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy);

}  // namespace opspace

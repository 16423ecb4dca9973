#pragma once
// A structural pass over URDF text (tinyxml2) that runs before urdfdom. It gives what urdfdom
// does not keep: the document order of joints and the line of every element, and it turns every
// malformed input into a ModelError that names the file, the element and the problem.

#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

#include <opspace/model/model_error.hpp>

namespace opspace {

struct UrdfOutline {
  std::vector<std::string> joint_order;  ///< every <joint>, in document order
  std::map<std::string, int> link_line;  ///< link name -> line of its <link> element
  std::map<std::string, int> joint_line;
  std::string root_link;
};

/// Validates the structure and the physical numbers of a URDF document.
/// Errors: malformed XML, no <robot>, unnamed or duplicate links/joints, missing
/// <parent>/<child>, references to unknown links, unknown joint types, zero axes, missing limits
/// on revolute/prismatic joints, lower > upper, non-finite numbers, negative mass, an inertia
/// with a negative eigenvalue, a link with two parents, several roots, cycles, bad mimic targets.
/// Warnings: a moving link without mass, an inertia that breaks the triangle inequality,
/// a semi-definite (point or line) inertia with mass.
/// The nearest tensor (Frobenius norm, same principal axes) whose principal moments satisfy
/// the triangle inequality: with e1 <= e2 <= e3 and d = (e3 - e1 - e2) / 3 > 0, the moments
/// become (e1 + d, e2 + d, e3 - d). Returns the input unchanged when it already satisfies it.
/// Simbody cannot represent a body that breaks the inequality, so the loader uses this and
/// says so in a warning.
Eigen::Matrix3d nearestPhysicalInertia(const Eigen::Matrix3d& I, double* shift = nullptr);

UrdfOutline outlineUrdf(const std::string& xml, const std::string& source,
                        std::vector<ModelWarning>* warnings);

}  // namespace opspace

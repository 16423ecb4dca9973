#pragma once
// The analytic singularity factors of the shipped robots with a closed-form det J (paper
// section 5.3): the PUMA 560, the Stanford arm, the planar 2R and the Panda's wrist point. Their
// lengths come from the shipped URDFs (systems/README.md). They are found for a robot model by
// its structure, never by a file name: the same movable joints (names, types, order) and the same
// geometry (every link's pose at probe configurations, to 1e-9). A renamed copy of a shipped
// URDF gets its factors; an edited one (another length, axis or joint) does not.

#include <memory>
#include <string>
#include <vector>

#include <opspace/dynamics/numeric_singularities.hpp>
#include <opspace/dynamics/singularity_measures.hpp>
#include <opspace/model/robot_model.hpp>

namespace opspace {

/// The closed form whose structure `robot` has, or nullptr.
std::shared_ptr<const AnalyticSingularityModel> findAnalyticSingularities(const RobotModel& robot);

/// Every singularity factor of a robot's operational point: the closed forms of
/// findAnalyticSingularities where they describe the point's task, then the numeric factor
/// "sigma_min" of any robot (singularityModelFor, toolkit/dynamics/numeric_singularities).
/// Null for a task with more rows than coordinates and no closed form. Throws Unsupported for a
/// floating base or mimic joints without a closed form, BadInput for a point on an unknown link.
std::shared_ptr<const SingularityModel> findSingularities(const RobotModel& robot, const OperationalPoint& point);

/// The closed form of a shipped robot by its registry name ("puma560", "stanford_arm",
/// "planar_2r", "panda"); throws BadInput listing them for another name.
std::shared_ptr<const AnalyticSingularityModel> shippedAnalyticSingularities(const std::string& name);

/// The registry names of the shipped robots with a closed form.
std::vector<std::string> shippedAnalyticSingularityNames();

}  // namespace opspace

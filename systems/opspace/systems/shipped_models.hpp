#pragma once
// Models of the shipped systems by name, with the operational point their registry gives:
//
//   const opspace::Model panda = opspace::shippedModel("panda");             // systems/robots.toml
//   const opspace::Model mm = opspace::shippedModel("spatial_3r_on_puma");   // systems/macro_mini.toml
//   const opspace::Model pair = opspace::shippedModel("two_panda");          // systems/multi_arm.toml
//
// A robot is loaded from its URDF; a macro/mini system is composed into one Simbody system
// (the mini's point, links "macro/...", "mini/..."); a multi-arm system is the closed chain
// with the grasps welded, its point on the object (the Simbody route: a closed chain has no
// kernel, and route() / fallbackReason() say so). For a system of your own, compose it and
// load the URDF text (docs/api.md): Model::fromUrdfString(composeMacroMini(spec).urdf_xml, ...).

#include <string>
#include <vector>

#include <opspace/model.hpp>

namespace opspace {

/// Throws BadInput listing every shipped name when `name` is none of them.
Model shippedModel(const std::string& name, ModelRoute route = ModelRoute::Kernel);

/// The names shippedModel accepts: the robots, then the macro/mini and multi-arm systems.
std::vector<std::string> shippedModelNames();

}  // namespace opspace

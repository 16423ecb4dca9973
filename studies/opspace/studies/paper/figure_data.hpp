#pragma once
// The data of the paper report's reviewer figures that no study writes (issue #19), as JSON
// text for studies/plots/plot_paper_figures.py; `opspace paper` writes it to figures/<name>.json
// and draws figures/<name>.png from it.
//
//   ellipseFigureJson   the classic inertia-ellipse figure: the planar 2R and the PUMA 560 (in its
//                       vertical plane, q1 = 0) drawn at a few configurations, from bent to
//                       nearly stretched, with the operational point's inertias:
//                         Lambda_v = ((J A^-1 J^T)_vv)^-1 (kg), the translational block, and for
//                         the PUMA's 6-D wrist task Lambda_w = ((J A^-1 J^T)_ww)^-1 (kg m^2),
//                         the rotational one, apart;
//                       and each link's origin, so that the arm is drawn.
//   theorem3FigureJson  Theorem 3 (eq. 33) on the shipped two_planar_3r carry at its nominal pose:
//                       Lambda_L of the object, Lambda_i of each arm alone at the object's point,
//                       and Lambda_+ of the closed chain from Simbody's constrained dynamics (not
//                       the sum), each 3 x 3 (x, y, theta); the arms' and the object's link
//                       origins.
//
// Each link is drawn as the segment from its parent link's origin to its own (joints of one
// coordinate and fixed joints; a floating or planar joint, e.g. the held object's, is not a
// segment). JSON layout: see the functions.

#include <string>

namespace opspace::studies::paper {

/// {"robots": [{"name", "plane": "xy" | "xz", "point_link", "configurations": [{"q": [..],
///   "segments": [[[x, y, z], [x, y, z]], ..], "point": [x, y, z], "Lambda_v": 3 x 3 rows (the
///   planar 2R: its x, y task padded with z = 0 rows and columns), "Lambda_w": 3 x 3 rows or
///   null, "sigma_ratio": sigma_min / sigma_max of the translational Jacobian}]}]}
std::string ellipseFigureJson();

/// {"system", "point": [x, y, z], "segments": [...] (the arms), "object_outline": the box's
///  x-y rectangle as 5 points,
///  "Lambda_L", "Lambda_arms": [3 x 3, ..], "Lambda_plus": 3 x 3, "Lambda_sum": 3 x 3,
///  "relative_difference": max |sum - Lambda_+| / max |Lambda_+|}
std::string theorem3FigureJson();

}  // namespace opspace::studies::paper

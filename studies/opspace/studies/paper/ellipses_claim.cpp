// Claim "ellipses" (§4, the inertia ellipsoids): see claims.hpp.

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Simbody.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/studies/paper/detail/claim_tolerance.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
namespace {


/// A planar 2R arm written out (links along their x axes, joints about z): the parameters read
/// from its URDF, A(q) and the tip Jacobian J(q) (rows vx, vy) in closed form.
struct Planar2R {
  double l1 = 0, l2 = 0, m1 = 0, m2 = 0, c1 = 0, c2 = 0, I1 = 0, I2 = 0;

  static Planar2R fromUrdf(const std::string& path) {
    const urdf::ModelInterfaceSharedPtr u = urdf::parseURDFFile(path);
    if (!u) throw std::runtime_error(path + ": cannot parse");
    auto need = [&](bool ok, const std::string& what) {
      if (!ok) throw std::runtime_error(path + ": the 2R closed form needs " + what);
    };
    const auto link1 = u->getLink("link1"), link2 = u->getLink("link2");
    const auto joint2 = u->getJoint("joint2"), tip = u->getJoint("tip_joint");
    need(link1 && link2 && joint2 && tip && link1->inertial && link2->inertial, "links link1, link2 with inertials, joints joint2, tip_joint");
    Planar2R p;
    p.l1 = joint2->parent_to_joint_origin_transform.position.x;
    p.l2 = tip->parent_to_joint_origin_transform.position.x;
    need(joint2->parent_to_joint_origin_transform.position.y == 0 && tip->parent_to_joint_origin_transform.position.y == 0,
         "the links along x");
    p.m1 = link1->inertial->mass;
    p.m2 = link2->inertial->mass;
    p.c1 = link1->inertial->origin.position.x;
    p.c2 = link2->inertial->origin.position.x;
    need(link1->inertial->origin.position.y == 0 && link2->inertial->origin.position.y == 0, "the centres of mass on the x axes");
    p.I1 = link1->inertial->izz;
    p.I2 = link2->inertial->izz;
    return p;
  }
  Eigen::Matrix2d A(const Eigen::Vector2d& q) const {
    const double c = std::cos(q(1));
    Eigen::Matrix2d a;
    a(0, 0) = I1 + m1 * c1 * c1 + I2 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * c);
    a(0, 1) = a(1, 0) = I2 + m2 * (c2 * c2 + l1 * c2 * c);
    a(1, 1) = I2 + m2 * c2 * c2;
    return a;
  }
  Eigen::Matrix2d J(const Eigen::Vector2d& q) const {
    const double s1 = std::sin(q(0)), c1_ = std::cos(q(0)), s12 = std::sin(q(0) + q(1)), c12 = std::cos(q(0) + q(1));
    Eigen::Matrix2d j;
    j << -l1 * s1 - l2 * s12, -l2 * s12, l1 * c1_ + l2 * c12, l2 * c12;
    return j;
  }
};

struct Grid {
  std::string robot, tip, task;
  std::vector<std::string> joints;  ///< the two swept joints
  double lo[2], hi[2];
};

}  // namespace

ClaimResult ellipsesClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("ellipses");
  c.command = "opspace paper (claim ellipses); opspace study run planar_2r_ellipses; opspace study run puma_ellipses";
  c.checks = {
      {"closed_form_2r", "planar 2R: max |Lambda - (J A^-1 J^T)^-1 closed form| / max |Lambda| against 64 n eps cond(A) cond(Lambda^-1)"},
      {"kinetic_energy",
       "|2 T - m_k| / m_k with T Simbody's kinetic energy of qdot = A^-1 J^T (m_k u_k), per principal axis, against "
       "64 n eps cond(A) cond(Lambda^-1)"},
      {"principal_velocity",
       "max |v - u_k| of that motion, v the point's velocity from Simbody's kinematics, against 64 n eps cond(A) cond(Lambda^-1)"},
  };
  const std::vector<Grid> grids = {{"planar_2r", "tip", "vx,vy", {"joint1", "joint2"}, {-M_PI / 2, 0.15}, {M_PI / 2, 2.9}},
                                   {"puma560", "link6", "position", {"joint2", "joint3"}, {-2.6, -0.8}, {-0.5, 2.2}}};
  std::ostringstream table;
  table << std::left << std::setw(12) << "robot" << std::right << std::setw(8) << "points" << std::setw(14) << "mass range (kg)";
  for (const auto& k : c.checks) table << std::setw(20) << k.name;
  table << "\n" << std::setw(34) << "" << "(worst residual / tolerance)\n";
  long total = 0;
  for (const Grid& g : grids) {
    const ShippedRobot shipped = findShippedRobot(g.robot);
    const RobotModel model = RobotModel::fromUrdfFile(shipped.urdf_path);
    OperationalPoint point;
    point.link = g.tip;
    point.task = TaskSelection::parse(g.task);
    const Model api = Model::referencing(model, {point});
    const bool closed_form = g.robot == "planar_2r";
    const Planar2R two_r = closed_form ? Planar2R::fromUrdf(shipped.urdf_path) : Planar2R{};
    int swept[2];
    for (int a = 0; a < 2; ++a) swept[a] = model.joint(g.joints[static_cast<size_t>(a)]).q_index;
    std::vector<ClaimCheck> mine;
    for (const auto& k : c.checks) mine.push_back(ClaimCheck{k.name, k.what});
    double m_lo = std::numeric_limits<double>::infinity(), m_hi = 0;
    SimTK::State state = model.defaultState();
    const int points = std::max(2, options.grid);
    for (int i = 0; i < points; ++i)
      for (int j = 0; j < points; ++j) {
        ++total;
        Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
        q(swept[0]) = g.lo[0] + (g.hi[0] - g.lo[0]) * i / (points - 1);
        q(swept[1]) = g.lo[1] + (g.hi[1] - g.lo[1]) * j / (points - 1);
        char where[96];
        std::snprintf(where, sizeof where, "%s at %s = %.3f, %s = %.3f", g.robot.c_str(), g.joints[0].c_str(), q(swept[0]),
                      g.joints[1].c_str(), q(swept[1]));
        auto both = [&](int k, double residual, double tolerance) {
          c.checks[k].record(residual, tolerance, where);
          mine[k].record(residual, tolerance, where);
        };
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
        const OperationalSpaceModel osm = impl.operational_space(api, q, zero);
        const Eigen::MatrixXd& A = osm.joint.A;
        const double tol = detail::dynamicsTolerance(osm);
        if (closed_form) {
          const Eigen::Vector2d q2(q(swept[0]), q(swept[1]));  // joint1, joint2
          const Eigen::Matrix2d Jc = two_r.J(q2);
          const Eigen::Matrix2d Lc = (Jc * two_r.A(q2).inverse() * Jc.transpose()).inverse();
          const double residual = osm.Lambda ? (*osm.Lambda - Lc).cwiseAbs().maxCoeff() / Lc.cwiseAbs().maxCoeff()
                                             : std::numeric_limits<double>::infinity();
          both(0, residual, tol);
        }
        const InertiaEllipsoid e = impl.inertia_ellipsoid(osm, point.task);
        const auto lu = A.partialPivLu();
        for (Eigen::Index k = 0; k < e.mass.size(); ++k) {
          const double m_k = e.mass(k);
          m_lo = std::min(m_lo, m_k);
          m_hi = std::max(m_hi, m_k);
          Eigen::VectorXd F = Eigen::VectorXd::Zero(point.task.size());
          for (size_t r = 0; r < e.rows.size(); ++r) F(e.rows[r]) = m_k * e.task_directions(static_cast<Eigen::Index>(r), k);
          const Eigen::VectorXd qdot = lu.solve(osm.task.J.transpose() * F);
          model.setState(state, q, qdot);
          const double energy = model.system().calcKineticEnergy(state);
          both(1, std::abs(2.0 * energy - m_k) / m_k, tol);
          TaskKinematics tk;
          computeTaskKinematics(model, state, point, tk);
          const Eigen::VectorXd v = tk.J * qdot;
          double worst = 0;
          for (size_t r = 0; r < e.rows.size(); ++r)
            worst = std::max(worst, std::abs(v(e.rows[r]) - e.task_directions(static_cast<Eigen::Index>(r), k)));
          both(2, worst, tol);
        }
      }
    char range[48];
    std::snprintf(range, sizeof range, "%.3g .. %.3g", m_lo, m_hi);
    table << std::left << std::setw(12) << g.robot << std::right << std::setw(8) << points * points << std::setw(14) << range;
    for (const auto& k : mine) table << std::setw(20) << detail::ratioText(k);
    table << "\n";
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " grid points; " + detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper

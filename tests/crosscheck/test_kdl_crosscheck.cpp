// `opspace inspect`, run as a user runs it, against a third-party implementation: Orocos KDL
// (Debian's liborocos-kdl, with kdl_parser building its tree from the same URDF).
//
// The URDFs are written by someone else: DART's example models (Debian package dart-doc,
// BSD-2-clause), read in place from /usr/share/doc/dart/data/urdf, never copied here:
//   - Barrett WAM (7 DOF; inertial frames rotated by rpy; joint names with a '/' prefix),
//   - KUKA KR5 sixx R650 (6 DOF; a file name with spaces),
//   - DRC-Hubo (51 revolute joints in a tree; the task is on one hand).
// Our shipped PUMA 560, Stanford arm and Panda are checked the same way.
//
// KDL's routes differ from Simbody's: A from ChainDynParam's composite-inertia recursion (and,
// for the tree, from n inverse-dynamics solves of TreeIdSolver_RNE), b and g from RNE, J from
// its Jacobian solvers, Jdot qdot from ChainJntToJacDotSolver. The task quantities (eqs. 17,
// 21, 23, 24) are then composed here from KDL's A, b, g, J, Jdot qdot with LU factorizations
// (opspace uses Cholesky). Configurations are seeded random inside the joint limits, kept
// only where cond(Lambda^-1) < 1e6 ("well conditioned" in the sense; the rows mix
// metres and radians, so 1e4..1e5 is typical away from singularities).

#include <opspace/io/data_directory.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <gtest/gtest.h>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl/treejnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <Eigen/LU>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>
#include "support/cli_runner.hpp"
#include "support/matrix_compare.hpp"
#include "support/random_configurations.hpp"
#include "support/reference_dynamics.hpp"

namespace opspace::test {
namespace {

struct Case {
  const char* name;
  std::string urdf;
  std::string tip;
  Eigen::Vector3d point;  // on the tip link, in its frame
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string thirdParty(const std::string& rel) { return std::string(OPSPACE_THIRD_PARTY_URDF_DIR) + "/" + rel; }
std::string shipped(const std::string& rel) { return systemsDirectory() + "/models/" + rel; }

/// What KDL says, in opspace's coordinate order (mapped by joint name).
struct KdlResult {
  Eigen::MatrixXd A, A_rne, J;
  Eigen::VectorXd b, g, jdot_qdot;
};

class Kdl {
 public:
  Kdl(const std::string& urdf, const std::string& tip, const Eigen::Vector3d& point,
      const std::vector<std::string>& joint_names) {
    if (!kdl_parser::treeFromFile(urdf, tree_)) throw std::runtime_error("kdl_parser failed on " + urdf);
    // The operational point as an extra massless segment: KDL then reports J and Jdot qdot
    // of exactly that point.
    const std::string point_segment = "opspace_operational_point";
    tree_.addSegment(KDL::Segment(point_segment, KDL::Joint(KDL::Joint::None),
                                  KDL::Frame(KDL::Vector(point.x(), point.y(), point.z()))),
                     tip);
    point_segment_ = point_segment;
    if (!tree_.getChain(tree_.getRootSegment()->first, point_segment, chain_))
      throw std::runtime_error("no KDL chain to " + tip);
    n_ = static_cast<int>(tree_.getNrOfJoints());
    if (n_ != static_cast<int>(joint_names.size())) throw std::runtime_error("joint count differs");
    std::map<std::string, int> ours;
    for (size_t i = 0; i < joint_names.size(); ++i) ours[joint_names[i]] = static_cast<int>(i);
    tree_index_.assign(n_, -1);
    for (const auto& [name, element] : tree_.getSegments()) {
      const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
      if (j.getType() == KDL::Joint::None) continue;
      tree_index_[GetTreeElementQNr(element)] = ours.at(j.getName());
    }
    for (unsigned s = 0; s < chain_.getNrOfSegments(); ++s) {
      const KDL::Joint& j = chain_.getSegment(s).getJoint();
      if (j.getType() != KDL::Joint::None) chain_index_.push_back(ours.at(j.getName()));
    }
    serial_ = static_cast<int>(chain_index_.size()) == n_;
  }

  bool serial() const { return serial_; }

  KdlResult evaluate(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, const Eigen::Vector3d& gravity) {
    const KDL::JntArray tq = toTree(q), tqd = toTree(qd), zero(n_);
    KdlResult r;
    KDL::TreeIdSolver_RNE rne_g(tree_, KDL::Vector(gravity.x(), gravity.y(), gravity.z()));
    KDL::TreeIdSolver_RNE rne(tree_, KDL::Vector::Zero());
    KDL::JntArray tau(n_);
    rne_g.CartToJnt(tq, zero, zero, {}, tau);
    r.g = fromTree(tau.data);
    rne.CartToJnt(tq, tqd, zero, {}, tau);
    r.b = fromTree(tau.data);
    r.A_rne.resize(n_, n_);
    for (int k = 0; k < n_; ++k) {
      KDL::JntArray e(n_);
      e(k) = 1.0;
      rne.CartToJnt(tq, zero, e, {}, tau);
      r.A_rne.col(tree_index_[k]) = fromTree(tau.data);
    }
    r.A = r.A_rne;
    if (serial_) {  // composite-inertia route as well (it exists for chains only)
      KDL::ChainDynParam dyn(chain_, KDL::Vector::Zero());
      KDL::JntSpaceInertiaMatrix M(n_);
      dyn.JntToMass(toChain(q), M);
      r.A = fromChain(M.data);
    }
    KDL::TreeJntToJacSolver tree_jac(tree_);
    KDL::Jacobian J(n_);
    tree_jac.JntToJac(tq, J, point_segment_);
    // The tree solver's reference point is the segment's frame origin, expressed in the base
    // frame (as the chain solver's), checked against the chain solver below.
    r.J = Eigen::MatrixXd::Zero(6, n_);
    for (int k = 0; k < n_; ++k) r.J.col(tree_index_[k]) = J.data.col(k);
    const int nc = static_cast<int>(chain_index_.size());
    KDL::JntArray cq(nc), cqd(nc);
    for (int k = 0; k < nc; ++k) {
      cq(k) = q(chain_index_[k]);
      cqd(k) = qd(chain_index_[k]);
    }
    KDL::Jacobian Jc(nc);
    KDL::ChainJntToJacSolver(chain_).JntToJac(cq, Jc);
    Eigen::MatrixXd J_chain = Eigen::MatrixXd::Zero(6, n_);
    for (int k = 0; k < nc; ++k) J_chain.col(chain_index_[k]) = Jc.data.col(k);
    EXPECT_TRUE(matricesNear(r.J, J_chain, roundoff(n_))) << "KDL's tree and chain Jacobians disagree";
    KDL::Twist t;
    KDL::ChainJntToJacDotSolver(chain_).JntToJacDot(KDL::JntArrayVel(cq, cqd), t);
    r.jdot_qdot.resize(6);
    r.jdot_qdot << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z();
    return r;
  }

 private:
  KDL::JntArray toTree(const Eigen::VectorXd& x) const {
    KDL::JntArray a(n_);
    for (int k = 0; k < n_; ++k) a(k) = x(tree_index_[k]);
    return a;
  }
  KDL::JntArray toChain(const Eigen::VectorXd& x) const {
    KDL::JntArray a(n_);
    for (int k = 0; k < n_; ++k) a(k) = x(chain_index_[k]);
    return a;
  }
  Eigen::VectorXd fromTree(const Eigen::VectorXd& x) const {
    Eigen::VectorXd out(n_);
    for (int k = 0; k < n_; ++k) out(tree_index_[k]) = x(k);
    return out;
  }
  Eigen::MatrixXd fromChain(const Eigen::MatrixXd& m) const {
    Eigen::MatrixXd out(n_, n_);
    for (int i = 0; i < n_; ++i)
      for (int k = 0; k < n_; ++k) out(chain_index_[i], chain_index_[k]) = m(i, k);
    return out;
  }

  KDL::Tree tree_;
  KDL::Chain chain_;
  std::string point_segment_;
  int n_ = 0;
  bool serial_ = false;
  std::vector<int> tree_index_, chain_index_;  // KDL index -> opspace index
};

/// Largest relative discrepancy seen per quantity, over all cases (printed at the end, so the
/// issue's "about 1e-12" can be quoted as measured).
std::map<std::string, double>& worst() {
  static std::map<std::string, double> w;
  return w;
}

double relativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  const double scale = std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff());
  return scale > 0 ? (a - b).cwiseAbs().maxCoeff() / scale : 0.0;
}

class KdlCrossCheck : public ::testing::TestWithParam<Case> {
 protected:
  static void TearDownTestSuite() {
    std::cout << "[ worst relative difference opspace inspect vs KDL, all cases ]\n";
    for (const auto& [k, v] : worst()) std::cout << "  " << k << ": " << v << "\n";
  }
  void expectAgree(const std::string& what, const Eigen::MatrixXd& ours, const Eigen::MatrixXd& kdl, double rel) {
    double& w = worst()[what];
    w = std::max(w, relativeDifference(ours, kdl));
    EXPECT_TRUE(matricesNear(ours, kdl, rel)) << GetParam().name << ": " << what;
  }
};

constexpr double kAgreement = 1e-12;  // the acceptance level, relative to the largest entry
// Lambda^-1 mixes m/N and rad/(N m) rows, so even good configurations have cond ~1e4..1e5.
constexpr double kWellConditioned = 1e6;

TEST_P(KdlCrossCheck, InspectAgreesWithKdl) {
  const Case c = GetParam();
  const RobotModel model = RobotModel::fromUrdfFile(c.urdf);
  Kdl kdl(c.urdf, c.tip, c.point, model.coordinateNames());
  const Eigen::Vector3d gravity(0.3, -0.2, -9.81);  // not along an axis, to catch a frame mix-up
  RandomConfigurations rc;
  int checked = 0;
  for (int attempt = 0; checked < 4 && attempt < 100; ++attempt) {
    const Eigen::VectorXd q = rc.q(model), qd = rc.qdot(model, 1.5);
    const KdlResult k = kdl.evaluate(q, qd, gravity);
    // Task quantities composed from KDL's numbers with LU (opspace factorizes with Cholesky).
    const Eigen::MatrixXd AinvJt = k.A.partialPivLu().solve(k.J.transpose());
    const Eigen::MatrixXd Linv = k.J * AinvJt;
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Linv).eigenvalues();
    const double cond = ev.maxCoeff() / ev.minCoeff();
    if (!(ev.minCoeff() > 0 && cond < kWellConditioned)) continue;
    ++checked;
    const Eigen::MatrixXd L = Linv.fullPivLu().inverse();
    const Eigen::MatrixXd Jbar = AinvJt * L;
    const Eigen::VectorXd mu = Jbar.transpose() * k.b - L * k.jdot_qdot;
    const Eigen::VectorXd p = Jbar.transpose() * k.g;

    std::ostringstream args;
    args.precision(17);
    args << "inspect " << shellQuote(c.urdf) << " --tip " << shellQuote(c.tip) << " --point="
         << c.point.x() << "," << c.point.y() << "," << c.point.z() << " --q=" << csv(q)
         << " --qdot=" << csv(qd) << " --gravity=" << csv(gravity) << " --json";
    const CliResult r = runCli(OPSPACE_CLI, args.str());
    ASSERT_EQ(r.code, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["singular"], false);
    SCOPED_TRACE("q = " + csv(q) + ", qdot = " + csv(qd) + ", cond(Lambda^-1) = " + std::to_string(cond));
    expectAgree("A", jsonMatrix(j["A"]), k.A, kAgreement);
    if (kdl.serial()) expectAgree("A (KDL RNE columns vs composite inertia)", k.A_rne, k.A, kAgreement);
    expectAgree("b", jsonMatrix(j["b"]), k.b, kAgreement);
    expectAgree("g", jsonMatrix(j["g"]), k.g, kAgreement);
    expectAgree("J", jsonMatrix(j["J"]), k.J, kAgreement);
    expectAgree("Jdot_qdot", jsonMatrix(j["Jdot_qdot"]), k.jdot_qdot, kAgreement);
    expectAgree("Lambda_inv", jsonMatrix(j["Lambda_inv"]), Linv, kAgreement);
    // First-order perturbation bound: inverting Lambda^-1 multiplies the relative discrepancy
    // of its inputs by cond(Lambda^-1); Jbar also goes through A^-1, so cond(A) adds in.
    const double input = kEps + std::max({relativeDifference(jsonMatrix(j["A"]), k.A),
                                          relativeDifference(jsonMatrix(j["J"]), k.J),
                                          relativeDifference(jsonMatrix(j["Lambda_inv"]), Linv)});
    const Eigen::VectorXd evA = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(k.A).eigenvalues();
    const double condA = evA.maxCoeff() / evA.minCoeff();
    const double inv_tol = std::max(kAgreement, 4 * cond * input);
    const double jbar_tol = std::max(kAgreement, 4 * (cond + condA) * input);
    expectAgree("Lambda", jsonMatrix(j["Lambda"]), L, inv_tol);
    expectAgree("Jbar", jsonMatrix(j["Jbar"]), Jbar, jbar_tol);
    expectAgree("mu", jsonMatrix(j["mu"]), mu, inv_tol);
    expectAgree("p", jsonMatrix(j["p"]), p, inv_tol);
  }
  EXPECT_EQ(checked, 4) << "too few well-conditioned configurations drawn";
}

TEST_P(KdlCrossCheck, OurTestReferenceAgreesOnTheSameFile) {
  // The suite's own RNEA/energy-sum reference (tests/support) as a third route on the same URDF.
  const Case c = GetParam();
  const RobotModel model = RobotModel::fromUrdfFile(c.urdf);
  std::ifstream in(c.urdf);
  const std::string xml((std::istreambuf_iterator<char>(in)), {});
  const Eigen::Vector3d gravity(0.3, -0.2, -9.81);
  const ReferenceDynamics ref(xml, gravity);
  Kdl kdl(c.urdf, c.tip, c.point, model.coordinateNames());
  RandomConfigurations rc;
  for (int s = 0; s < 3; ++s) {
    const Eigen::VectorXd q = rc.q(model), qd = rc.qdot(model, 1.5), zero = Eigen::VectorXd::Zero(model.nq());
    const KdlResult k = kdl.evaluate(q, qd, gravity);
    EXPECT_TRUE(matricesNear(ref.massMatrix(q), k.A, kAgreement)) << c.name;
    EXPECT_TRUE(matricesNear(ref.inverseDynamics(q, qd, zero, false), k.b, kAgreement)) << c.name;
    EXPECT_TRUE(matricesNear(ref.inverseDynamics(q, zero, zero, true), k.g, kAgreement)) << c.name;
    EXPECT_TRUE(matricesNear(ref.jacobian(q, c.tip, c.point), k.J, kAgreement)) << c.name;
    EXPECT_TRUE(matricesNear(ref.jacobianBias(q, qd, c.tip, c.point), k.jdot_qdot, kAgreement)) << c.name;
  }
}

INSTANTIATE_TEST_SUITE_P(
    ThirdPartyAndShipped, KdlCrossCheck,
    ::testing::Values(Case{"BarrettWam_dart", thirdParty("wam/wam.urdf"), "/wam7", {0.01, -0.02, 0.06}},
                      Case{"KukaKr5_dart", thirdParty("KR5/KR5 sixx R650.urdf"), "palm", {0, 0, 0.05}},
                      Case{"DrcHuboLeftHand_dart", thirdParty("drchubo/drchubo.urdf"), "Body_LWR", {0.0, 0.0, -0.1}},
                      Case{"Puma560", shipped("puma560.urdf"), "link6", {0, 0, 0.1}},
                      Case{"StanfordArm", shipped("stanford_arm.urdf"), "tool", {0, 0, 0.05}},
                      Case{"Panda", shipped("panda.urdf"), "panda_link8", {0, 0, 0.1}}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace opspace::test

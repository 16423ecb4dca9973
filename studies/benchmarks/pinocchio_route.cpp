// Compiled with NDEBUG (studies/benchmarks/CMakeLists.txt): Pinocchio as its users build it. In
// an optimized build the rest of the binary has Eigen's asserts off too (EIGEN_NO_DEBUG), so
// Eigen's inline code agrees across translation units; a Debug build of bench_kernel mixes them.
#include "pinocchio_route.hpp"

#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include <stdexcept>
#include <string>

namespace opspace::bench {

struct PinocchioRoute::Impl {
  pinocchio::Model model;
  std::unique_ptr<pinocchio::Data> data;
  pinocchio::FrameIndex frame = 0;
  std::vector<int> coordinate;  ///< Pinocchio's q index of each model coordinate
  Eigen::VectorXd q, v;
  pinocchio::Data::Matrix6x J;
};

PinocchioRoute::PinocchioRoute(const std::vector<PinocchioJoint>& joints, int body, const Eigen::Vector3d& p_M,
                               const Eigen::Vector3d& gravity, bool lean)
    : impl_(std::make_unique<Impl>()), lean_(lean) {
  Impl& s = *impl_;
  s.model.gravity.linear(gravity);
  std::vector<pinocchio::JointIndex> id(joints.size());
  s.coordinate.assign(joints.size(), -1);
  for (size_t k = 0; k < joints.size(); ++k) {
    const PinocchioJoint& j = joints[k];
    if (j.parent >= static_cast<int>(k)) throw std::invalid_argument("pinocchio route: joints must come after their parents");
    const pinocchio::JointIndex parent = j.parent < 0 ? 0 : id[static_cast<size_t>(j.parent)];
    const pinocchio::SE3 placement(j.R_PF, j.p_PF);
    const std::string name = "j" + std::to_string(k);
    id[k] = j.revolute ? s.model.addJoint(parent, pinocchio::JointModelRZ(), placement, name)
                       : s.model.addJoint(parent, pinocchio::JointModelPX(), placement, name);
    if (j.mass > 0) {
      const Eigen::Vector3d c = j.mass_moment / j.mass;
      const Eigen::Matrix3d I_c = j.I_M - j.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
      s.model.appendBodyToJoint(id[k], pinocchio::Inertia(j.mass, c, I_c), pinocchio::SE3::Identity());
    }
    if (j.q < 0 || j.q >= static_cast<int>(joints.size())) throw std::invalid_argument("pinocchio route: a joint's coordinate is out of range");
    s.coordinate[static_cast<size_t>(j.q)] = s.model.joints[id[k]].idx_q();
  }
  for (int c : s.coordinate)
    if (c < 0) throw std::invalid_argument("pinocchio route: a model coordinate has no joint");
  const pinocchio::JointIndex carrier = body < 0 ? 0 : id[static_cast<size_t>(body)];
  s.frame = s.model.addFrame(pinocchio::Frame("point", carrier, pinocchio::SE3(Eigen::Matrix3d::Identity(), p_M), pinocchio::OP_FRAME));
  s.data = std::make_unique<pinocchio::Data>(s.model);
  s.q.setZero(s.model.nq);
  s.v.setZero(s.model.nv);
  s.J.setZero(6, s.model.nv);
}

PinocchioRoute::~PinocchioRoute() = default;

void PinocchioRoute::update(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, Eigen::Ref<Eigen::MatrixXd> A,
                            Eigen::Ref<Eigen::MatrixXd> J_o, Eigen::Ref<Eigen::VectorXd> b, Eigen::Ref<Eigen::VectorXd> g,
                            Eigen::Ref<Eigen::Matrix<double, 6, 1>> Jdot_qdot_o) {
  Impl& s = *impl_;
  const int n = static_cast<int>(s.coordinate.size());
  for (int i = 0; i < n; ++i) s.q(s.coordinate[static_cast<size_t>(i)]) = q(i), s.v(s.coordinate[static_cast<size_t>(i)]) = qdot(i);
  pinocchio::Data& d = *s.data;
  if (lean_) {
    // The lean path: CRBA in the world convention (which also gives the joint Jacobians and
    // poses), the bias forces and the gravity; the point's velocity-product acceleration from
    // the bias pass, whose accelerations carry -gravity from the root: a = a_gf + (iMo) g.
    pinocchio::crba(s.model, d, s.q, pinocchio::Convention::WORLD);
    pinocchio::nonLinearEffects(s.model, d, s.q, s.v);
    const pinocchio::JointIndex carrier = s.model.frames[s.frame].parentJoint;
    d.a[carrier] = d.a_gf[carrier] + d.oMi[carrier].actInv(s.model.gravity);  // before the gravity pass reuses a_gf
    pinocchio::computeGeneralizedGravity(s.model, d, s.q);
  } else {
    pinocchio::computeAllTerms(s.model, d, s.q, s.v);
  }
  pinocchio::updateFramePlacement(s.model, d, s.frame);
  s.J.setZero();
  pinocchio::getFrameJacobian(s.model, d, s.frame, pinocchio::LOCAL_WORLD_ALIGNED, s.J);
  const pinocchio::Motion a = pinocchio::getFrameClassicalAcceleration(s.model, d, s.frame, pinocchio::LOCAL_WORLD_ALIGNED);
  for (int r = 0; r < n; ++r) {
    const int pr = s.coordinate[static_cast<size_t>(r)];
    for (int c = 0; c < n; ++c) {
      const int pc = s.coordinate[static_cast<size_t>(c)];
      A(r, c) = pr <= pc ? d.M(pr, pc) : d.M(pc, pr);  // CRBA fills the upper triangle
    }
    g(r) = d.g(pr);
    b(r) = d.nle(pr) - d.g(pr);
    for (int k = 0; k < 6; ++k) J_o(k, r) = s.J(k, pr);  // Pinocchio's rows [v; w], as the kernel's
  }
  Jdot_qdot_o.head<3>() = a.linear();
  Jdot_qdot_o.tail<3>() = a.angular();
}

}  // namespace opspace::bench

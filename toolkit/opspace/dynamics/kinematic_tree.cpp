#include <opspace/dynamics/kinematic_tree.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <stdexcept>


namespace opspace {

namespace {

Eigen::Matrix3d rotation(const SimTK::Rotation& R) {
  Eigen::Matrix3d out;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out(i, j) = R[i][j];
  return out;
}
Eigen::Vector3d vec(const SimTK::Vec3& v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

}  // namespace

KinematicTree KinematicTree::compile(const RobotModel& model) {
  if (model.hasMimicJoints()) throw Unsupported("kinematic tree: " + model.name() + " has mimic joints (not supported yet)");
  KinematicTree t;
  t.nq_ = model.nq();
  t.gravity_ = model.options().gravity;
  const SimTK::SimbodyMatterSubsystem& matter = model.matter();
  // Only pins, sliders and welds (checked first: the probing below sets one coordinate at a time,
  // which is no valid state for a floating joint's quaternion).
  for (int i = 1; i < matter.getNumBodies(); ++i) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(SimTK::MobilizedBodyIndex(i));
    if (!SimTK::MobilizedBody::Pin::isInstanceOf(mb) && !SimTK::MobilizedBody::Slider::isInstanceOf(mb) &&
        !SimTK::MobilizedBody::Weld::isInstanceOf(mb))
      throw Unsupported("kinematic tree: " + model.name() + ": body " + std::to_string(i) + " has an unsupported mobilizer");
  }
  // Independent coordinate of each Simbody q, found by setting one coordinate at a time.
  SimTK::State s = model.defaultState();
  std::vector<int> independent(static_cast<size_t>(s.getNQ()), -1);
  for (int k = 0; k < model.nq(); ++k) {
    Eigen::VectorXd q = Eigen::VectorXd::Zero(model.nq());
    q(k) = 0.5;
    model.setState(s, q, Eigen::VectorXd::Zero(model.nv()));
    for (int i = 0; i < s.getNQ(); ++i)
      if (s.getQ()[i] != 0.0) independent[static_cast<size_t>(i)] = k;
  }
  std::vector<int> index_of(static_cast<size_t>(matter.getNumBodies()), -1);
  for (int i = 1; i < matter.getNumBodies(); ++i) {
    const SimTK::MobilizedBody& mb = matter.getMobilizedBody(SimTK::MobilizedBodyIndex(i));
    TreeBody b;
    const int parent = mb.getParentMobilizedBody().getMobilizedBodyIndex();
    b.parent = parent == 0 ? -1 : index_of[static_cast<size_t>(parent)];
    if (SimTK::MobilizedBody::Pin::isInstanceOf(mb)) b.kind = TreeBody::Kind::Revolute;
    else if (SimTK::MobilizedBody::Slider::isInstanceOf(mb)) b.kind = TreeBody::Kind::Prismatic;
    else if (SimTK::MobilizedBody::Weld::isInstanceOf(mb)) b.kind = TreeBody::Kind::Weld;
    else throw Unsupported("kinematic tree: " + model.name() + ": body " + std::to_string(i) + " has an unsupported mobilizer");
    if (b.kind != TreeBody::Kind::Weld) b.q = independent[static_cast<size_t>(mb.getFirstQIndex(s))];
    const SimTK::Transform X_PF = mb.getDefaultInboardFrame(), X_BM = mb.getDefaultOutboardFrame();
    b.R_PF = rotation(X_PF.R());
    b.p_PF = vec(X_PF.p());
    const SimTK::Transform X_MB = ~X_BM;
    b.R_MB = rotation(X_MB.R());
    b.p_MB = vec(X_MB.p());
    const SimTK::MassProperties mp = mb.getBody().getDefaultRigidBodyMassProperties();
    b.mass = mp.getMass();
    b.com = vec(mp.getMassCenter());
    const SimTK::Vec3 moments = mp.getInertia().getMoments(), products = mp.getInertia().getProducts();  // xx yy zz; xy xz yz
    Eigen::Matrix3d I_B;
    I_B << moments[0], products[0], products[1], products[0], moments[1], products[2], products[1], products[2], moments[2];
    b.I_com = I_B - b.mass * (b.com.squaredNorm() * Eigen::Matrix3d::Identity() - b.com * b.com.transpose());
    index_of[static_cast<size_t>(i)] = static_cast<int>(t.bodies_.size());
    t.simbody_index_.push_back(i);
    t.bodies_.push_back(b);
  }
  for (const auto& name : model.linkNames()) t.links_.emplace_back(name, model.linkFrame(name));
  return t;
}

int KinematicTree::body(const std::string& link, Eigen::Matrix3d* R_BL, Eigen::Vector3d* p_BL) const {
  for (const auto& [name, f] : links_)
    if (name == link) {
      if (R_BL) *R_BL = f.R_BL;
      if (p_BL) *p_BL = f.p_BL;
      if (f.body == 0) return -1;
      for (size_t k = 0; k < simbody_index_.size(); ++k)
        if (simbody_index_[k] == f.body) return static_cast<int>(k);
    }
  throw BadInput("kinematic tree: unknown link '" + link + "'");
}

void KinematicTree::forwardKinematics(const Eigen::VectorXd& q, Pose& pose) const {
  const size_t n = bodies_.size();
  pose.R.resize(n);
  pose.p.resize(n);
  pose.axis.resize(n);
  pose.origin.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const TreeBody& b = bodies_[i];
    const Eigen::Matrix3d R_P = b.parent < 0 ? Eigen::Matrix3d::Identity() : pose.R[static_cast<size_t>(b.parent)];
    const Eigen::Vector3d p_P = b.parent < 0 ? Eigen::Vector3d::Zero() : pose.p[static_cast<size_t>(b.parent)];
    const Eigen::Matrix3d R_F = R_P * b.R_PF;
    const Eigen::Vector3d p_F = p_P + R_P * b.p_PF;
    Eigen::Matrix3d R_M = R_F;
    Eigen::Vector3d p_M = p_F;
    if (b.kind == TreeBody::Kind::Revolute) {  // Simbody's Pin: about F's z
      R_M = R_F * Eigen::AngleAxisd(q(b.q), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      pose.axis[i] = R_F.col(2);
    } else if (b.kind == TreeBody::Kind::Prismatic) {  // Simbody's Slider: along F's x
      p_M = p_F + q(b.q) * R_F.col(0);
      pose.axis[i] = R_F.col(0);
    }
    pose.origin[i] = p_F;
    pose.R[i] = R_M * b.R_MB;
    pose.p[i] = p_M + R_M * b.p_MB;
  }
}

void KinematicTree::jacobian(const Pose& pose, int b, const Eigen::Vector3d& p_B, Eigen::MatrixXd& J) const {
  J.setZero(6, nq_);
  if (b < 0) return;
  const Eigen::Vector3d point = pose.p[static_cast<size_t>(b)] + pose.R[static_cast<size_t>(b)] * p_B;
  for (int i = b; i >= 0; i = bodies_[static_cast<size_t>(i)].parent) {
    const TreeBody& body = bodies_[static_cast<size_t>(i)];
    const Eigen::Vector3d& a = pose.axis[static_cast<size_t>(i)];
    if (body.kind == TreeBody::Kind::Revolute) {
      J.block<3, 1>(0, body.q) += a.cross(point - pose.origin[static_cast<size_t>(i)]);
      J.block<3, 1>(3, body.q) += a;
    } else if (body.kind == TreeBody::Kind::Prismatic) {
      J.block<3, 1>(0, body.q) += a;
    }
  }
}

void KinematicTree::jacobianDerivatives(const Pose& pose, int b, const Eigen::Vector3d& p_B,
                                        std::vector<Eigen::MatrixXd>& dJ) const {
  dJ.assign(static_cast<size_t>(nq_), Eigen::MatrixXd::Zero(6, nq_));
  if (b < 0) return;
  const Eigen::Vector3d point = pose.p[static_cast<size_t>(b)] + pose.R[static_cast<size_t>(b)] * p_B;
  std::vector<int> path;  // the moving joints from the point's body to the base
  for (int i = b; i >= 0; i = bodies_[static_cast<size_t>(i)].parent)
    if (bodies_[static_cast<size_t>(i)].kind != TreeBody::Kind::Weld) path.push_back(i);
  auto Jv = [&](int k) -> Eigen::Vector3d {
    const Eigen::Vector3d& a = pose.axis[static_cast<size_t>(k)];
    return bodies_[static_cast<size_t>(k)].kind == TreeBody::Kind::Revolute
               ? Eigen::Vector3d(a.cross(point - pose.origin[static_cast<size_t>(k)]))
               : a;
  };
  for (size_t ii = 0; ii < path.size(); ++ii) {
    const TreeBody& bi = bodies_[static_cast<size_t>(path[ii])];
    const Eigen::Vector3d& a_i = pose.axis[static_cast<size_t>(path[ii])];
    const Eigen::Vector3d r_i = point - pose.origin[static_cast<size_t>(path[ii])];
    for (size_t kk = 0; kk < path.size(); ++kk) {
      const TreeBody& bk = bodies_[static_cast<size_t>(path[kk])];
      Eigen::MatrixXd& D = dJ[static_cast<size_t>(bk.q)];
      if (kk > ii) {  // k carries joint i (nearer the base)
        if (bk.kind != TreeBody::Kind::Revolute) continue;  // a slide moves a_i and P alike
        const Eigen::Vector3d& a_k = pose.axis[static_cast<size_t>(path[kk])];
        const Eigen::Vector3d da = a_k.cross(a_i);
        if (bi.kind == TreeBody::Kind::Revolute) {
          D.block<3, 1>(0, bi.q) += da.cross(r_i) + a_i.cross(a_k.cross(r_i));
          D.block<3, 1>(3, bi.q) += da;
        } else {
          D.block<3, 1>(0, bi.q) += da;
        }
      } else if (bi.kind == TreeBody::Kind::Revolute) {  // k is i or beyond it: only P moves
        D.block<3, 1>(0, bi.q) += a_i.cross(Jv(path[kk]));
      }
    }
  }
}

void KinematicTree::massMatrix(const Pose& pose, Eigen::MatrixXd& A) const {
  A.setZero(nq_, nq_);
  Eigen::MatrixXd J;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const TreeBody& b = bodies_[i];
    if (b.mass == 0) continue;
    jacobian(pose, static_cast<int>(i), b.com, J);
    const Eigen::Matrix3d I_world = pose.R[i] * b.I_com * pose.R[i].transpose();
    A += b.mass * J.topRows<3>().transpose() * J.topRows<3>() + J.bottomRows<3>().transpose() * I_world * J.bottomRows<3>();
  }
}

void KinematicTree::massMatrixCrba(const Pose& pose, Eigen::MatrixXd& A) const {
  const size_t n = bodies_.size();
  A.setZero(nq_, nq_);
  std::vector<Eigen::Matrix<double, 6, 6>> Ic(n);
  std::vector<Eigen::Matrix<double, 6, 1>> S(n, Eigen::Matrix<double, 6, 1>::Zero());
  auto skew = [](const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
    return m;
  };
  for (size_t i = 0; i < n; ++i) {
    const TreeBody& b = bodies_[i];
    const Eigen::Vector3d c = pose.p[i] + pose.R[i] * b.com;
    const Eigen::Matrix3d C = skew(c), I_c = pose.R[i] * b.I_com * pose.R[i].transpose();
    Ic[i].topLeftCorner<3, 3>() = I_c - b.mass * C * C;
    Ic[i].topRightCorner<3, 3>() = b.mass * C;
    Ic[i].bottomLeftCorner<3, 3>() = -b.mass * C;
    Ic[i].bottomRightCorner<3, 3>() = b.mass * Eigen::Matrix3d::Identity();
    if (b.kind == TreeBody::Kind::Revolute) {
      S[i].head<3>() = pose.axis[i];
      S[i].tail<3>() = pose.origin[i].cross(pose.axis[i]);
    } else if (b.kind == TreeBody::Kind::Prismatic) {
      S[i].tail<3>() = pose.axis[i];
    }
  }
  for (size_t k = n; k-- > 0;)
    if (bodies_[k].parent >= 0) Ic[static_cast<size_t>(bodies_[k].parent)] += Ic[k];
  for (size_t i = 0; i < n; ++i) {
    const TreeBody& b = bodies_[i];
    if (b.q < 0) continue;
    const Eigen::Matrix<double, 6, 1> F = Ic[i] * S[i];
    A(b.q, b.q) = S[i].dot(F);
    for (int j = b.parent; j >= 0; j = bodies_[static_cast<size_t>(j)].parent) {
      const TreeBody& bj = bodies_[static_cast<size_t>(j)];
      if (bj.q < 0) continue;
      A(b.q, bj.q) = A(bj.q, b.q) = S[static_cast<size_t>(j)].dot(F);
    }
  }
}

void KinematicTree::gravity(const Pose& pose, Eigen::VectorXd& g) const {
  g.setZero(nq_);
  Eigen::MatrixXd J;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const TreeBody& b = bodies_[i];
    if (b.mass == 0) continue;
    jacobian(pose, static_cast<int>(i), b.com, J);
    g -= b.mass * J.topRows<3>().transpose() * gravity_;
  }
}

void KinematicTree::motion(const Pose& pose, const Eigen::VectorXd& qdot, Motion& m) const {
  const size_t n = bodies_.size();
  m.w.assign(n, Eigen::Vector3d::Zero());
  m.alpha.assign(n, Eigen::Vector3d::Zero());
  m.v.assign(n, Eigen::Vector3d::Zero());
  m.a.assign(n, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < n; ++i) {
    const TreeBody& b = bodies_[i];
    Eigen::Vector3d wp = Eigen::Vector3d::Zero(), ap = wp, vp = wp, acp = wp, pp = wp;
    if (b.parent >= 0) {
      const size_t P = static_cast<size_t>(b.parent);
      wp = m.w[P], ap = m.alpha[P], vp = m.v[P], acp = m.a[P], pp = pose.p[P];
    }
    // A point x fixed in the parent moves with v = vp + wp x (x - pp), a = acp + ap x r + wp x (wp x r).
    auto vel = [&](const Eigen::Vector3d& x) { return Eigen::Vector3d(vp + wp.cross(x - pp)); };
    auto acc = [&](const Eigen::Vector3d& x) {
      const Eigen::Vector3d r = x - pp;
      return Eigen::Vector3d(acp + ap.cross(r) + wp.cross(wp.cross(r)));
    };
    const Eigen::Vector3d& pi = pose.p[i];
    if (b.kind == TreeBody::Kind::Revolute) {
      const Eigen::Vector3d& o = pose.origin[i];
      const Eigen::Vector3d u = pose.axis[i] * qdot(b.q);  // relative angular velocity, axis fixed in the parent
      m.w[i] = wp + u;
      m.alpha[i] = ap + wp.cross(u);
      const Eigen::Vector3d r = pi - o;  // o is on the axis: fixed in the parent and in the body
      m.v[i] = vel(o) + m.w[i].cross(r);
      m.a[i] = acc(o) + m.alpha[i].cross(r) + m.w[i].cross(m.w[i].cross(r));
    } else if (b.kind == TreeBody::Kind::Prismatic) {
      const Eigen::Vector3d u = pose.axis[i] * qdot(b.q);  // relative velocity, along an axis fixed in the parent
      m.w[i] = wp;
      m.alpha[i] = ap;
      m.v[i] = vel(pi) + u;
      m.a[i] = acc(pi) + 2.0 * wp.cross(u);
    } else {
      m.w[i] = wp;
      m.alpha[i] = ap;
      m.v[i] = vel(pi);
      m.a[i] = acc(pi);
    }
  }
}

void KinematicTree::coriolis(const Pose& pose, const Motion& m, Eigen::VectorXd& b) const {
  b.setZero(nq_);
  Eigen::MatrixXd J;
  for (size_t i = 0; i < bodies_.size(); ++i) {
    const TreeBody& body = bodies_[i];
    if (body.mass == 0) continue;
    const Eigen::Vector3d r = pose.R[i] * body.com;
    const Eigen::Vector3d a_com = m.a[i] + m.alpha[i].cross(r) + m.w[i].cross(m.w[i].cross(r));
    const Eigen::Matrix3d I_world = pose.R[i] * body.I_com * pose.R[i].transpose();
    jacobian(pose, static_cast<int>(i), body.com, J);
    b += J.topRows<3>().transpose() * (body.mass * a_com) +
         J.bottomRows<3>().transpose() * (I_world * m.alpha[i] + m.w[i].cross(I_world * m.w[i]));
  }
}

Eigen::Matrix<double, 6, 1> KinematicTree::jdotQdot(const Pose& pose, const Motion& m, int b, const Eigen::Vector3d& p_B) const {
  Eigen::Matrix<double, 6, 1> out = Eigen::Matrix<double, 6, 1>::Zero();
  if (b < 0) return out;
  const size_t i = static_cast<size_t>(b);
  const Eigen::Vector3d r = pose.R[i] * p_B;
  out.head<3>() = m.a[i] + m.alpha[i].cross(r) + m.w[i].cross(m.w[i].cross(r));
  out.tail<3>() = m.alpha[i];
  return out;
}

}  // namespace opspace

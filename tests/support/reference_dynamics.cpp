#include "reference_dynamics.hpp"

#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <stdexcept>
#include <tinyxml2.h>

#include <cstdio>

namespace opspace::test {
namespace {

// The <origin> of an element, read from the XML text itself (not through urdfdom's quaternion,
// whose roll-pitch-yaw round trip loses ~1e-9 near pitch = pi/2): R = Rz(y) Ry(p) Rx(r).
Eigen::Matrix4d originOf(const tinyxml2::XMLElement* parent) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const tinyxml2::XMLElement* o = parent ? parent->FirstChildElement("origin") : nullptr;
  if (!o) return T;
  double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0};
  if (const char* t = o->Attribute("xyz")) std::sscanf(t, "%lf %lf %lf", &xyz[0], &xyz[1], &xyz[2]);
  if (const char* t = o->Attribute("rpy")) std::sscanf(t, "%lf %lf %lf", &rpy[0], &rpy[1], &rpy[2]);
  T.topLeftCorner<3, 3>() = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  return T;
}

const tinyxml2::XMLElement* findNamed(const tinyxml2::XMLElement* robot, const char* tag,
                                      const std::string& name) {
  for (auto* e = robot->FirstChildElement(tag); e; e = e->NextSiblingElement(tag))
    if (name == e->Attribute("name")) return e;
  return nullptr;
}

Eigen::Matrix4d motion(int kind, const Eigen::Vector3d& axis, double q) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  if (kind == 0) T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(q, axis).toRotationMatrix();
  if (kind == 1) T.topRightCorner<3, 1>() = axis * q;
  return T;
}

}  // namespace

ReferenceDynamics::ReferenceDynamics(const std::string& xml, const Eigen::Vector3d& gravity)
    : gravity_(gravity) {
  auto model = urdf::parseURDF(xml);
  if (!model) throw std::runtime_error("reference: urdfdom could not parse the URDF");
  // Document order of joints, read independently of the toolkit.
  tinyxml2::XMLDocument doc;
  doc.Parse(xml.c_str());
  std::vector<std::string> order;
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  for (auto* j = robot->FirstChildElement("joint"); j;
       j = j->NextSiblingElement("joint"))
    order.push_back(j->Attribute("name"));

  std::map<std::string, int> full_index;  // movable joint -> index in the full vector
  for (const auto& name : order) {
    auto j = model->getJoint(name);
    if (j->type == urdf::Joint::FIXED) continue;
    if (j->type == urdf::Joint::FLOATING || j->type == urdf::Joint::PLANAR)
      throw std::runtime_error("reference: floating/planar joints are not supported");
    full_index[name] = n_full_++;
  }
  std::map<std::string, int> ind_index;
  for (const auto& name : order) {
    auto j = model->getJoint(name);
    if (j->type == urdf::Joint::FIXED || j->mimic) continue;
    ind_index[name] = n_ind_++;
  }
  S_ = Eigen::MatrixXd::Zero(n_full_, n_ind_);
  offset_ = Eigen::VectorXd::Zero(n_full_);
  for (const auto& [name, k] : full_index) {
    auto j = model->getJoint(name);
    if (j->mimic) {
      S_(k, ind_index.at(j->mimic->joint_name)) = j->mimic->multiplier;
      offset_(k) = j->mimic->offset;
    } else {
      S_(k, ind_index.at(name)) = 1.0;
    }
  }

  std::function<void(urdf::LinkConstSharedPtr, int)> add = [&](urdf::LinkConstSharedPtr link,
                                                               int parent) {
    Body b;
    b.name = link->name;
    b.parent = parent;
    b.X_PJ = Eigen::Matrix4d::Identity();
    b.axis = Eigen::Vector3d::UnitX();
    if (auto j = link->parent_joint) {
      b.X_PJ = originOf(findNamed(robot, "joint", j->name));
      b.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z);
      if (b.axis.norm() > 0) b.axis.normalize();
      if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) b.kind = kRevolute;
      if (j->type == urdf::Joint::PRISMATIC) b.kind = kPrismatic;
      if (b.kind != kFixed) b.coord = full_index.at(j->name);
    }
    b.com.setZero();
    b.I_c.setZero();
    if (link->inertial) {
      const auto* link_xml = findNamed(robot, "link", link->name);
      const Eigen::Matrix4d X_LI = originOf(link_xml->FirstChildElement("inertial"));
      const auto& in = *link->inertial;
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Eigen::Matrix3d R = X_LI.topLeftCorner<3, 3>();
      b.mass = in.mass;
      b.com = X_LI.topRightCorner<3, 1>();
      b.I_c = R * I * R.transpose();
    }
    const int me = static_cast<int>(bodies_.size());
    bodies_.push_back(b);
    for (const auto& child : link->child_links) add(child, me);
  };
  add(model->getRoot(), -1);
}

Eigen::VectorXd ReferenceDynamics::full(const Eigen::VectorXd& x, bool positions) const {
  if (x.size() != n_ind_) throw std::invalid_argument("reference: wrong vector size");
  return positions ? Eigen::VectorXd(S_ * x + offset_) : Eigen::VectorXd(S_ * x);
}

int ReferenceDynamics::bodyIndex(const std::string& link) const {
  for (size_t i = 0; i < bodies_.size(); ++i)
    if (bodies_[i].name == link) return static_cast<int>(i);
  throw std::invalid_argument("reference: unknown link " + link);
}

bool ReferenceDynamics::isAncestor(int joint_body, int body) const {
  for (int b = body; b >= 0; b = bodies_[b].parent)
    if (b == joint_body) return true;
  return false;
}

ReferenceDynamics::Kinematics ReferenceDynamics::kinematics(const Eigen::VectorXd& q,
                                                            const Eigen::VectorXd& qd,
                                                            const Eigen::VectorXd& qdd,
                                                            const Eigen::Vector3d& a0) const {
  const size_t nb = bodies_.size();
  Kinematics k;
  k.T.resize(nb);
  k.z.resize(nb);
  k.w.resize(nb);
  k.dw.resize(nb);
  k.v.resize(nb);
  k.a.resize(nb);
  for (size_t i = 0; i < nb; ++i) {
    const Body& b = bodies_[i];
    if (b.parent < 0) {
      k.T[i] = Eigen::Matrix4d::Identity();
      k.z[i].setZero();
      k.w[i].setZero();
      k.dw[i].setZero();
      k.v[i].setZero();
      k.a[i] = a0;
      continue;
    }
    const int p = b.parent;
    const double qi = b.coord >= 0 ? q(b.coord) : 0.0;
    const double qdi = b.coord >= 0 ? qd(b.coord) : 0.0;
    const double qddi = b.coord >= 0 ? qdd(b.coord) : 0.0;
    const Eigen::Matrix4d T_J = k.T[p] * b.X_PJ;
    k.T[i] = T_J * motion(b.kind, b.axis, qi);
    const Eigen::Vector3d z = T_J.topLeftCorner<3, 3>() * b.axis;
    k.z[i] = z;
    const Eigen::Vector3d r = k.T[i].topRightCorner<3, 1>() - k.T[p].topRightCorner<3, 1>();
    const Eigen::Vector3d& wp = k.w[p];
    if (b.kind == kRevolute) {
      k.w[i] = wp + z * qdi;
      k.dw[i] = k.dw[p] + z * qddi + wp.cross(z * qdi);
      k.v[i] = k.v[p] + wp.cross(r);
      k.a[i] = k.a[p] + k.dw[p].cross(r) + wp.cross(wp.cross(r));
    } else {
      k.w[i] = wp;
      k.dw[i] = k.dw[p];
      k.v[i] = k.v[p] + wp.cross(r) + z * qdi;
      k.a[i] = k.a[p] + k.dw[p].cross(r) + wp.cross(wp.cross(r)) + 2.0 * wp.cross(z * qdi) +
               z * qddi;
    }
  }
  return k;
}

Eigen::VectorXd ReferenceDynamics::inverseDynamics(const Eigen::VectorXd& q_ind,
                                                   const Eigen::VectorXd& qd_ind,
                                                   const Eigen::VectorXd& qdd_ind,
                                                   bool with_gravity) const {
  const Eigen::VectorXd q = full(q_ind, true), qd = full(qd_ind, false), qdd = full(qdd_ind, false);
  // Gravity enters as an upward acceleration of the base (Luh-Walker-Paul).
  const Eigen::Vector3d a0 = with_gravity ? Eigen::Vector3d(-gravity_) : Eigen::Vector3d::Zero();
  const Kinematics k = kinematics(q, qd, qdd, a0);
  const size_t nb = bodies_.size();
  std::vector<Eigen::Vector3d> f(nb, Eigen::Vector3d::Zero()), n(nb, Eigen::Vector3d::Zero());
  for (size_t i = 0; i < nb; ++i) {
    const Body& b = bodies_[i];
    const Eigen::Matrix3d R = k.T[i].topLeftCorner<3, 3>();
    const Eigen::Vector3d rc = R * b.com;
    const Eigen::Vector3d ac = k.a[i] + k.dw[i].cross(rc) + k.w[i].cross(k.w[i].cross(rc));
    const Eigen::Matrix3d I = R * b.I_c * R.transpose();
    f[i] = b.mass * ac;                                                   // about the COM
    n[i] = I * k.dw[i] + k.w[i].cross(I * k.w[i]) + rc.cross(f[i]);       // about the origin
  }
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n_full_);
  for (int i = static_cast<int>(nb) - 1; i > 0; --i) {
    const Body& b = bodies_[i];
    if (b.coord >= 0) tau(b.coord) = k.z[i].dot(b.kind == kRevolute ? n[i] : f[i]);
    const int p = b.parent;
    const Eigen::Vector3d r = k.T[i].topRightCorner<3, 1>() - k.T[p].topRightCorner<3, 1>();
    f[p] += f[i];
    n[p] += n[i] + r.cross(f[i]);
  }
  return S_.transpose() * tau;
}

Eigen::MatrixXd ReferenceDynamics::massMatrix(const Eigen::VectorXd& q_ind) const {
  const Eigen::VectorXd q = full(q_ind, true);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_full_);
  const Kinematics k = kinematics(q, zero, zero, Eigen::Vector3d::Zero());
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n_full_, n_full_);
  for (size_t i = 1; i < bodies_.size(); ++i) {
    const Body& b = bodies_[i];
    const Eigen::Matrix3d R = k.T[i].topLeftCorner<3, 3>();
    const Eigen::Vector3d c = k.T[i].topRightCorner<3, 1>() + R * b.com;
    Eigen::MatrixXd Jv = Eigen::MatrixXd::Zero(3, n_full_), Jw = Eigen::MatrixXd::Zero(3, n_full_);
    for (size_t j = 1; j < bodies_.size(); ++j) {
      const Body& bj = bodies_[j];
      if (bj.coord < 0 || !isAncestor(static_cast<int>(j), static_cast<int>(i))) continue;
      if (bj.kind == kRevolute) {
        Jw.col(bj.coord) += k.z[j];
        Jv.col(bj.coord) += k.z[j].cross(c - k.T[j].topRightCorner<3, 1>());
      } else {
        Jv.col(bj.coord) += k.z[j];
      }
    }
    A += b.mass * Jv.transpose() * Jv + Jw.transpose() * (R * b.I_c * R.transpose()) * Jw;
  }
  return S_.transpose() * A * S_;
}

Eigen::MatrixXd ReferenceDynamics::jacobian(const Eigen::VectorXd& q_ind, const std::string& link,
                                            const Eigen::Vector3d& p_L) const {
  const Eigen::VectorXd q = full(q_ind, true);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_full_);
  const Kinematics k = kinematics(q, zero, zero, Eigen::Vector3d::Zero());
  const int i = bodyIndex(link);
  const Eigen::Vector3d p = (k.T[i] * p_L.homogeneous()).head<3>();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6, n_full_);
  for (size_t j = 1; j < bodies_.size(); ++j) {
    const Body& bj = bodies_[j];
    if (bj.coord < 0 || !isAncestor(static_cast<int>(j), i)) continue;
    if (bj.kind == kRevolute) {
      J.block<3, 1>(0, bj.coord) += k.z[j].cross(p - k.T[j].topRightCorner<3, 1>());
      J.block<3, 1>(3, bj.coord) += k.z[j];
    } else {
      J.block<3, 1>(0, bj.coord) += k.z[j];
    }
  }
  return J * S_;
}

Eigen::VectorXd ReferenceDynamics::jacobianBias(const Eigen::VectorXd& q_ind,
                                                const Eigen::VectorXd& qd_ind,
                                                const std::string& link,
                                                const Eigen::Vector3d& p_L) const {
  const Eigen::VectorXd q = full(q_ind, true), qd = full(qd_ind, false);
  const Kinematics k = kinematics(q, qd, Eigen::VectorXd::Zero(n_full_), Eigen::Vector3d::Zero());
  const int i = bodyIndex(link);
  const Eigen::Vector3d r = k.T[i].topLeftCorner<3, 3>() * p_L;
  Eigen::VectorXd out(6);
  out.head<3>() = k.a[i] + k.dw[i].cross(r) + k.w[i].cross(k.w[i].cross(r));
  out.tail<3>() = k.dw[i];
  return out;
}

Eigen::Vector3d ReferenceDynamics::position(const Eigen::VectorXd& q_ind, const std::string& link,
                                            const Eigen::Vector3d& p_L) const {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_full_);
  const Kinematics k = kinematics(full(q_ind, true), zero, zero, Eigen::Vector3d::Zero());
  return (k.T[bodyIndex(link)] * p_L.homogeneous()).head<3>();
}

Eigen::Matrix3d ReferenceDynamics::rotation(const Eigen::VectorXd& q_ind,
                                            const std::string& link) const {
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n_full_);
  const Kinematics k = kinematics(full(q_ind, true), zero, zero, Eigen::Vector3d::Zero());
  return k.T[bodyIndex(link)].topLeftCorner<3, 3>();
}

}  // namespace opspace::test

#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include <opspace/dynamics/detail/kernel_dense_algebra.hpp>
#include <opspace/dynamics/kinematic_tree.hpp>

namespace opspace {

namespace {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v(2), v(1), v(2), 0, -v(0), -v(1), v(0), 0;
  return m;
}

// Spatial motion cross product  v x m  for v = [w; u], m = [a; b] (Plucker, [angular; linear]).
inline Vector6 crossMotion(const Vector6& v, const Vector6& m) {
  Vector6 out;
  const Eigen::Vector3d w = v.head<3>(), u = v.tail<3>(), a = m.head<3>(), b = m.tail<3>();
  out.head<3>() = w.cross(a);
  out.tail<3>() = u.cross(a) + w.cross(b);
  return out;
}
// Spatial force cross product  v x* f  for f = [n; F].
inline Vector6 crossForce(const Vector6& v, const Vector6& f) {
  Vector6 out;
  const Eigen::Vector3d w = v.head<3>(), u = v.tail<3>(), n = f.head<3>(), F = f.tail<3>();
  out.head<3>() = w.cross(n) + u.cross(F);
  out.tail<3>() = w.cross(F);
  return out;
}

// The spatial force I v of the inertia about the origin: [I w + h x u; m u - h x w].
inline Vector6 apply(const SpatialInertia& J, const Vector6& v) {
  const Eigen::Vector3d w = v.head<3>(), u = v.tail<3>();
  Vector6 out;
  out.head<3>() = J.I * w + J.h.cross(u);
  out.tail<3>() = J.m * u - J.h.cross(w);
  return out;
}
inline void add(SpatialInertia& to, const SpatialInertia& J) {
  to.m += J.m;
  to.h += J.h;
  to.I += J.I;
}
inline Matrix6 toMatrix6(const SpatialInertia& J) {
  Matrix6 M;
  const Eigen::Matrix3d H = skew(J.h);
  M << J.I, H, -H, J.m * Eigen::Matrix3d::Identity();
  return M;
}

}  // namespace

OperationalSpaceKernel OperationalSpaceKernel::compile(const RobotModel& model, const OperationalPoint& point) {
  if (model.hasMimicJoints())
    throw Unsupported("operational-space kernel: " + model.name() + " has mimic joints (not supported; use the Simbody route)");
  if (model.matter().getNumConstraints() > 0)
    throw Unsupported("operational-space kernel: " + model.name() +
                      " has constraints (closed chains stay on the Simbody route)");
  const KinematicTree tree = KinematicTree::compile(model);
  OperationalSpaceKernel k;
  k.name_ = model.name();
  k.n_ = tree.nq();
  k.gravity_ = model.options().gravity;
  const std::vector<TreeBody>& bodies = tree.bodies();
  // Each tree body's frame B in the moving frame M of the kernel joint that carries it.
  std::vector<int> owner(bodies.size(), -1);
  std::vector<Eigen::Matrix3d> R_OB(bodies.size());
  std::vector<Eigen::Vector3d> p_OB(bodies.size());
  // Mass, first moment and inertia about M's origin, accumulated per joint.
  std::vector<Eigen::Matrix3d> I_origin;
  for (size_t i = 0; i < bodies.size(); ++i) {
    const TreeBody& b = bodies[i];
    Eigen::Matrix3d R_OP = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p_OP = Eigen::Vector3d::Zero();
    int o = -1;
    if (b.parent >= 0) {
      const size_t P = static_cast<size_t>(b.parent);
      o = owner[P], R_OP = R_OB[P], p_OP = p_OB[P];
    }
    const Eigen::Matrix3d R_OF = R_OP * b.R_PF;
    const Eigen::Vector3d p_OF = p_OP + R_OP * b.p_PF;
    if (b.kind == TreeBody::Kind::Weld) {
      owner[i] = o;
      R_OB[i] = R_OF * b.R_MB;
      p_OB[i] = p_OF + R_OF * b.p_MB;
    } else {
      KernelJoint j;
      j.parent = o;
      j.revolute = b.kind == TreeBody::Kind::Revolute;
      j.q = b.q;
      j.R_PF = R_OF;
      j.p_PF = p_OF;
      owner[i] = static_cast<int>(k.joints_.size());
      R_OB[i] = b.R_MB;
      p_OB[i] = b.p_MB;
      k.joints_.push_back(j);
      I_origin.emplace_back(Eigen::Matrix3d::Zero());
    }
    if (owner[i] < 0 || b.mass == 0) continue;  // bodies welded to the base never move
    KernelJoint& j = k.joints_[static_cast<size_t>(owner[i])];
    const Eigen::Vector3d c = p_OB[i] + R_OB[i] * b.com;
    j.mass += b.mass;
    j.mass_moment += b.mass * c;
    I_origin[static_cast<size_t>(owner[i])] +=
        R_OB[i] * b.I_com * R_OB[i].transpose() + b.mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  }
  for (size_t j = 0; j < k.joints_.size(); ++j) k.joints_[j].I_M = I_origin[j];
  if (static_cast<int>(k.joints_.size()) != k.n_)
    throw BadInput("operational-space kernel: " + model.name() + ": coordinates and joints do not match");

  Eigen::Matrix3d R_BL;
  Eigen::Vector3d p_BL;
  const int b = tree.body(point.link, &R_BL, &p_BL);  // throws for an unknown link
  if (b < 0) {
    k.body_ = -1;
    k.R_ML_ = R_BL;
    k.p_M_ = p_BL + R_BL * point.p_L;
  } else {
    const size_t bi = static_cast<size_t>(b);
    k.body_ = owner[bi];
    k.R_ML_ = R_OB[bi] * R_BL;
    k.p_M_ = p_OB[bi] + R_OB[bi] * (p_BL + R_BL * point.p_L);
  }
  k.R_TB_ = point.R_BT.transpose();
  k.rows_ = point.task.rows;
  return k;
}

template <int MaxDof>
void OperationalSpaceKernel::prepare(KernelWorkspace<MaxDof>& ws, double relative_tolerance) const {
  if (n_ > MaxDof)
    throw Unsupported("operational-space kernel: " + name_ + " has " + std::to_string(n_) +
                      " joints, more than the workspace bound " + std::to_string(MaxDof));
  const int m = taskSize();
  ws.relative_tolerance = relative_tolerance;
  ws.A.setZero(n_, n_);
  ws.b.setZero(n_);
  ws.g.setZero(n_);
  ws.J_o.setZero(6, n_);
  ws.J.setZero(m, n_);
  ws.Jdot_qdot.setZero(m);
  ws.Lambda_inv.setZero(m, m);
  ws.Lambda.setZero(m, m);
  ws.Jbar.setZero(n_, m);
  ws.N_T.setZero(n_, n_);
  ws.mu.setZero(m);
  ws.p.setZero(m);
  ws.X.setZero(n_, m);
  ws.JT.setZero(n_, m);
  ws.L.setZero(n_, n_);
  ws.L_Lambda_inv.setZero(m, m);
}

template <int MaxDof>
void OperationalSpaceKernel::kinematics(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws) const {
  for (int i = 0; i < n_; ++i) {
    const KernelJoint& j = joints_[static_cast<size_t>(i)];
    const size_t I = static_cast<size_t>(i);
    Eigen::Matrix3d R_F = j.R_PF;
    Eigen::Vector3d p_F = j.p_PF;
    if (j.parent >= 0) {
      const size_t P = static_cast<size_t>(j.parent);
      R_F = ws.R[P] * j.R_PF;
      p_F = ws.origin[P] + ws.R[P] * j.p_PF;
    }
    const double qi = q(j.q);
    if (j.revolute) {  // Simbody's Pin: M = F rotated about F's z
      const double c = std::cos(qi), s = std::sin(qi);
      ws.R[I].col(0) = c * R_F.col(0) + s * R_F.col(1);
      ws.R[I].col(1) = c * R_F.col(1) - s * R_F.col(0);
      ws.R[I].col(2) = R_F.col(2);
      ws.origin[I] = p_F;
      ws.S[I].template head<3>() = R_F.col(2);
      ws.S[I].template tail<3>() = p_F.cross(R_F.col(2));
    } else {  // Simbody's Slider: M = F moved along F's x
      ws.R[I] = R_F;
      ws.origin[I] = p_F + qi * R_F.col(0);
      ws.S[I].template head<3>().setZero();
      ws.S[I].template tail<3>() = R_F.col(0);
    }
    // The body's spatial inertia about the base origin, base axes. With o the moving frame's
    // origin and h_o = R h' its first moment about o:
    //   h = m o + h_o,  I_O = R I_M R^T + m (|o|^2 1 - o o^T) + 2 (o.h_o) 1 - h_o o^T - o h_o^T.
    const Eigen::Vector3d& o = ws.origin[I];
    const Eigen::Matrix3d& R = ws.R[I];
    SpatialInertia& Ib = ws.Ib[I];
    const Eigen::Vector3d h_o = R * j.mass_moment;
    Ib.m = j.mass;
    Ib.h = j.mass * o + h_o;
    const Eigen::Matrix3d RI = R * j.I_M;
    const double oo = o.squaredNorm(), oh = o.dot(h_o);
    for (int c = 0; c < 3; ++c)
      for (int r = c; r < 3; ++r) {
        const double v = RI.row(r).dot(R.row(c)) - j.mass * o(r) * o(c) - h_o(r) * o(c) - o(r) * h_o(c) +
                         (r == c ? j.mass * oo + 2.0 * oh : 0.0);
        Ib.I(r, c) = v;
        Ib.I(c, r) = v;
      }
  }
  pointKinematics(ws);
}

// The operational point and its Jacobian (base frame, [v; w]), then task frame and rows, from
// the poses and joint axes of kinematics().
template <int MaxDof>
void OperationalSpaceKernel::pointKinematics(KernelWorkspace<MaxDof>& ws) const {
  if (body_ < 0) {
    ws.p_BP = p_M_;
    ws.R_BL = R_ML_;
  } else {
    const size_t K = static_cast<size_t>(body_);
    ws.p_BP = ws.origin[K] + ws.R[K] * p_M_;
    ws.R_BL = ws.R[K] * R_ML_;
  }
  ws.J_o.setZero(6, n_);
  for (int i = body_; i >= 0; i = joints_[static_cast<size_t>(i)].parent) {
    const Vector6& S = ws.S[static_cast<size_t>(i)];
    const Eigen::Vector3d w = S.template head<3>();
    const int c = joints_[static_cast<size_t>(i)].q;
    ws.J_o.template block<3, 1>(0, c) = R_TB_ * (S.template tail<3>() + w.cross(ws.p_BP));
    ws.J_o.template block<3, 1>(3, c) = R_TB_ * w;
  }
  for (size_t r = 0; r < rows_.size(); ++r) ws.J.row(static_cast<Eigen::Index>(r)) = ws.J_o.row(rows_[r]);
}

// Spatial velocities V, velocity-product accelerations a (qddot = 0) and the Newton-Euler
// body forces f = I a + V x* I V, base to tip; then Jdot qdot of the point.
template <int MaxDof>
void OperationalSpaceKernel::velocityTerms(const Eigen::Ref<const Eigen::VectorXd>& qdot, KernelWorkspace<MaxDof>& ws) const {
  for (int i = 0; i < n_; ++i) {
    const KernelJoint& j = joints_[static_cast<size_t>(i)];
    const size_t I = static_cast<size_t>(i);
    const Vector6 vJ = ws.S[I] * qdot(j.q);
    if (j.parent >= 0) {
      const size_t P = static_cast<size_t>(j.parent);
      ws.V[I] = ws.V[P] + vJ;
      ws.a[I] = ws.a[P] + crossMotion(ws.V[P], vJ);
    } else {
      ws.V[I] = vJ;
      ws.a[I].setZero();
    }
    // f = I a + V x* (I V).
    ws.f[I] = apply(ws.Ib[I], ws.a[I]) + crossForce(ws.V[I], apply(ws.Ib[I], ws.V[I]));
  }
  pointVelocityTerms(ws);
}

// Jdot qdot of the operational point from the spatial velocities and accelerations of
// velocityTerms().
template <int MaxDof>
void OperationalSpaceKernel::pointVelocityTerms(KernelWorkspace<MaxDof>& ws) const {
  Vector6 jdq = Vector6::Zero();
  if (body_ >= 0) {
    const size_t K = static_cast<size_t>(body_);
    const Eigen::Vector3d w = ws.V[K].template head<3>(), alpha = ws.a[K].template head<3>();
    const Eigen::Vector3d v = ws.V[K].template tail<3>() + w.cross(ws.p_BP);
    jdq.template head<3>() = R_TB_ * (ws.a[K].template tail<3>() + alpha.cross(ws.p_BP) + w.cross(v));
    jdq.template tail<3>() = R_TB_ * alpha;
  }
  ws.Jdot_qdot_o = jdq;
  for (size_t r = 0; r < rows_.size(); ++r) ws.Jdot_qdot(static_cast<Eigen::Index>(r)) = jdq(rows_[r]);
}

template <int MaxDof>
void OperationalSpaceKernel::algebra(KernelWorkspace<MaxDof>& ws) const {
  denseAlgebra(ws, false);
}

template <int MaxDof>
void OperationalSpaceKernel::denseAlgebra(KernelWorkspace<MaxDof>& ws, bool lambda_inv_only, bool A_factored) const {
  detail::DenseAlgebraArgs a;
  a.lambda_inv_only = lambda_inv_only;
  a.A_factored = A_factored;
  a.n = n_;
  a.m = taskSize();
  a.relative_tolerance = ws.relative_tolerance;
  a.A = ws.A.data(), a.J = ws.J.data(), a.b = ws.b.data(), a.g = ws.g.data(), a.Jdot_qdot = ws.Jdot_qdot.data();
  a.L = ws.L.data(), a.inv_diag_L = ws.inv_diag_L.data(), a.JT = ws.JT.data(), a.X = ws.X.data();
  a.L_Lambda_inv = ws.L_Lambda_inv.data(), a.inv_diag_L_Lambda_inv = ws.inv_diag_L_Lambda_inv.data();
  a.Lambda_inv = ws.Lambda_inv.data(), a.Lambda = ws.Lambda.data(), a.Jbar = ws.Jbar.data(), a.N_T = ws.N_T.data();
  a.mu = ws.mu.data(), a.p = ws.p.data();
  const detail::DenseAlgebraResult r = detail::denseAlgebra(a);
  if (r == detail::DenseAlgebraResult::MassMatrixNotPositiveDefinite)
    throw Singular("the joint-space inertia A of '" + name_ + "' is not positive definite (is a moving link massless?)");
  ws.singular = r == detail::DenseAlgebraResult::Singular;
}

template <int MaxDof>
void OperationalSpaceKernel::update(const Eigen::Ref<const Eigen::VectorXd>& q, const Eigen::Ref<const Eigen::VectorXd>& qdot,
                                    KernelWorkspace<MaxDof>& ws) const {
  kinematics(q, ws);
  velocityTerms(qdot, ws);
  massMatrixAndGravity(ws);
  biasForces(ws);
  algebra(ws);
}

template <int MaxDof>
void OperationalSpaceKernel::updateFrom(const OperationalSpaceKernel& primary_kernel, const KernelWorkspace<MaxDof>& primary,
                                        KernelWorkspace<MaxDof>& ws) const {
  if (primary_kernel.n_ != n_ || primary_kernel.joints_.size() != joints_.size())
    throw BadInput("operational-space kernel: updateFrom() needs two points of the same chain (" + name_ + ", " +
                   primary_kernel.name_ + ")");
  const size_t n = static_cast<size_t>(n_);
  std::copy_n(primary.R.begin(), n, ws.R.begin());
  std::copy_n(primary.origin.begin(), n, ws.origin.begin());
  std::copy_n(primary.S.begin(), n, ws.S.begin());
  std::copy_n(primary.V.begin(), n, ws.V.begin());
  std::copy_n(primary.a.begin(), n, ws.a.begin());
  std::copy_n(primary.inv_diag_L.begin(), n, ws.inv_diag_L.begin());
  ws.A = primary.A;
  ws.L = primary.L;
  ws.b = primary.b;
  ws.g = primary.g;
  pointKinematics(ws);
  pointVelocityTerms(ws);
  denseAlgebra(ws, false, true);
}

// Backward pass of the Newton-Euler forces of velocityTerms: accumulated tip to base, b = S^T f.
template <int MaxDof>
void OperationalSpaceKernel::biasForces(KernelWorkspace<MaxDof>& ws) const {
  for (int i = n_ - 1; i >= 0; --i) {
    const KernelJoint& j = joints_[static_cast<size_t>(i)];
    const size_t I = static_cast<size_t>(i);
    ws.b(j.q) = ws.S[I].dot(ws.f[I]);  // complete: every descendant has a larger index
    if (j.parent >= 0) ws.f[static_cast<size_t>(j.parent)] += ws.f[I];
  }
}

template <int MaxDof>
void OperationalSpaceKernel::inverseInertiaRecursive(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws,
                                                     Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>& Lambda_inv) const {
  kinematics(q, ws);
  // Articulated-body inertias, tip to base (in ws.Omega), with U = I^A S, D = S^T U.
  std::array<Vector6, MaxDof>& U = ws.f;  // reuse scratch
  std::array<double, MaxDof> D{};
  for (int i = 0; i < n_; ++i) ws.Omega[static_cast<size_t>(i)] = toMatrix6(ws.Ib[static_cast<size_t>(i)]);
  for (int i = n_ - 1; i >= 0; --i) {
    const size_t I = static_cast<size_t>(i);
    U[I].noalias() = ws.Omega[I] * ws.S[I];
    D[I] = ws.S[I].dot(U[I]);
    const int P = joints_[I].parent;
    if (P >= 0) ws.Omega[static_cast<size_t>(P)].noalias() += ws.Omega[I] - U[I] * (U[I].transpose() / D[I]);
  }
  // Inverse operational-space inertia of each body, base to tip:
  //   Omega_i = P_i^T Omega_parent P_i + S D^-1 S^T,  P_i = 1 - u S^T,  u = U / D,
  // expanded as the rank-two update Omega - S w^T - w S^T + (u.w + 1/D) S S^T, w = Omega u.
  std::array<Matrix6, MaxDof>& Omega = ws.Omega;  // the articulated inertias are consumed tip-first
  // Omega of a joint is needed by its children only, and every I^A is used above already.
  for (int i = 0; i < n_; ++i) {
    const size_t I = static_cast<size_t>(i);
    const Vector6 u = U[I] / D[I];
    const Vector6& S = ws.S[I];
    const int P = joints_[I].parent;
    if (P < 0) {
      Omega[I].noalias() = S * (S.transpose() / D[I]);
      continue;
    }
    const Matrix6& Op = Omega[static_cast<size_t>(P)];
    const Vector6 w = Op * u;
    Omega[I] = Op;
    Omega[I].noalias() -= S * w.transpose();
    Omega[I].noalias() -= w * S.transpose();
    Omega[I].noalias() += (u.dot(w) + 1.0 / D[I]) * (S * S.transpose());
  }
  // The point's [v; w] in the task frame from the body's spatial motion: T = [[-[x]x, 1], [1, 0]].
  Matrix6 T = Matrix6::Zero();
  T.template topLeftCorner<3, 3>() = -R_TB_ * skew(ws.p_BP);
  T.template topRightCorner<3, 3>() = R_TB_;
  T.template bottomLeftCorner<3, 3>() = R_TB_;
  const int m = taskSize();
  Lambda_inv.setZero(m, m);
  if (body_ < 0) return;
  const Matrix6 full = T * Omega[static_cast<size_t>(body_)] * T.transpose();
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < m; ++c) Lambda_inv(r, c) = full(rows_[static_cast<size_t>(r)], rows_[static_cast<size_t>(c)]);
}

// Backward pass without velocities: composite inertias, A (CRBA) and g.
template <int MaxDof>
void OperationalSpaceKernel::massMatrixAndGravity(KernelWorkspace<MaxDof>& ws) const {
  const Eigen::Vector3d minus_g = -gravity_;
  for (int i = 0; i < n_; ++i) ws.Ic[static_cast<size_t>(i)] = ws.Ib[static_cast<size_t>(i)];
  for (int i = n_ - 1; i >= 0; --i) {
    const KernelJoint& j = joints_[static_cast<size_t>(i)];
    const size_t I = static_cast<size_t>(i);
    const SpatialInertia& Ic = ws.Ic[I];  // complete: every descendant has a larger index
    const Vector6 F = apply(Ic, ws.S[I]);
    ws.A(j.q, j.q) = ws.S[I].dot(F);
    for (int a = j.parent; a >= 0; a = joints_[static_cast<size_t>(a)].parent) {
      const double v = ws.S[static_cast<size_t>(a)].dot(F);
      ws.A(j.q, joints_[static_cast<size_t>(a)].q) = v;
      ws.A(joints_[static_cast<size_t>(a)].q, j.q) = v;
    }
    ws.g(j.q) = ws.S[I].template head<3>().dot(Ic.h.cross(minus_g)) + Ic.m * ws.S[I].template tail<3>().dot(minus_g);
    if (j.parent >= 0) add(ws.Ic[static_cast<size_t>(j.parent)], Ic);
  }
}

template <int MaxDof>
void OperationalSpaceKernel::lambdaInverse(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws) const {
  kinematics(q, ws);
  massMatrixAndGravity(ws);
  denseAlgebra(ws, true);
}

template <int MaxDof>
void OperationalSpaceKernel::updateCoefficients(const Eigen::Ref<const Eigen::VectorXd>& q, KernelWorkspace<MaxDof>& ws,
                                                ServoCoefficients<MaxDof>& c) const {
  kinematics(q, ws);
  massMatrixAndGravity(ws);
  algebra(ws);  // its mu (from a stale b) is not used
  c.p_BP = ws.p_BP;
  c.singular = ws.singular;
  c.J = ws.J;
  const int m = taskSize(), pairs = n_ * (n_ + 1) / 2;
  c.Pi.setZero(m, pairs);
  if (ws.singular) return;
  c.Lambda = ws.Lambda;
  c.N_T = ws.N_T;
  c.p = ws.p;
  // mu(qdot) = Jbar^T b(qdot) - Lambda Jdot(qdot) qdot is a quadratic form in qdot; its
  // coefficients by polarization: Pi_ii = mu(e_i), Pi_ij = mu(e_i + e_j) - mu(e_i) - mu(e_j).
  typename KernelWorkspace<MaxDof>::template Vec<MaxDof> e;
  e.setZero(n_);
  typename KernelWorkspace<MaxDof>::template Vec<6> mu_e;
  auto mu_of = [&](typename KernelWorkspace<MaxDof>::template Vec<6>& out) {
    velocityTerms(e, ws);
    biasForces(ws);
    out.noalias() = ws.Jbar.transpose().lazyProduct(ws.b);
    out.noalias() -= ws.Lambda.lazyProduct(ws.Jdot_qdot);
  };
  for (int i = 0; i < n_; ++i) {  // diagonal terms first: column index of (i, i)
    e(i) = 1;
    mu_of(mu_e);
    c.Pi.col(i * (i + 1) / 2 + i) = mu_e;
    e(i) = 0;
  }
  for (int jj = 1; jj < n_; ++jj)
    for (int ii = 0; ii < jj; ++ii) {
      e(ii) = 1, e(jj) = 1;
      mu_of(mu_e);
      c.Pi.col(jj * (jj + 1) / 2 + ii) = mu_e - c.Pi.col(ii * (ii + 1) / 2 + ii) - c.Pi.col(jj * (jj + 1) / 2 + jj);
      e(ii) = 0, e(jj) = 0;
    }
}

template <int MaxDof>
void OperationalSpaceKernel::prepare(ServoIO<MaxDof>& io) const {
  const int m = taskSize();
  io.x_error.setZero(m);
  io.xdot_d.setZero(m);
  io.xddot_d.setZero(m);
  io.Gamma_0.setZero(n_);
  io.Gamma.setZero(n_);
  io.F.setZero(m);
  io.qq.setZero(n_ * (n_ + 1) / 2);
}

template <int MaxDof>
void servo(const ServoCoefficients<MaxDof>& c, const Eigen::Ref<const Eigen::VectorXd>& qdot, ServoIO<MaxDof>& io) {
  const Eigen::Index n = c.J.cols();
  Eigen::Index k = 0;
  for (Eigen::Index j = 0; j < n; ++j)
    for (Eigen::Index i = 0; i <= j; ++i) io.qq(k++) = qdot(i) * qdot(j);
  // F* = xddot_d - kv (xdot - xdot_d) - kp (x - x_d), xdot = J qdot.
  io.F = io.xddot_d + io.kv * io.xdot_d - io.kp * io.x_error;
  io.F.noalias() -= io.kv * c.J.lazyProduct(qdot);
  // F = Lambda F* + mu + p  (eq. 10 with eq. 23 factored as mu = Pi [qdot qdot]).
  typename KernelWorkspace<MaxDof>::template Vec<6> Fs = io.F;
  io.F.noalias() = c.Lambda.lazyProduct(Fs);
  io.F.noalias() += c.Pi.lazyProduct(io.qq);
  io.F += c.p;
  io.Gamma.noalias() = c.J.transpose().lazyProduct(io.F);   // eq. (25)
  io.Gamma.noalias() += c.N_T.lazyProduct(io.Gamma_0);
}

template <int MaxDof>
void computeOperationalSpaceModel(const OperationalSpaceKernel& kernel, const Eigen::Ref<const Eigen::VectorXd>& q,
                                  const Eigen::Ref<const Eigen::VectorXd>& qdot, const OperationalSpaceOptions& options,
                                  KernelWorkspace<MaxDof>& ws, OperationalSpaceModel& out) {
  ws.relative_tolerance = options.relative_tolerance;
  kernel.update(q, qdot, ws);
  reportKernelUpdate(kernel, ws, options, out);
}

template <int MaxDof>
void reportKernelUpdate(const OperationalSpaceKernel& kernel, const KernelWorkspace<MaxDof>& ws,
                        const OperationalSpaceOptions& options, OperationalSpaceModel& out) {
  out.joint.A = ws.A;
  out.joint.b = ws.b;
  out.joint.g = ws.g;
  out.task.p_BP = ws.p_BP;
  out.task.R_BL = ws.R_BL;
  out.task.J_o = ws.J_o;
  out.task.Jdot_qdot_o = ws.Jdot_qdot_o;
  out.task.J = ws.J;
  out.task.Jdot_qdot = ws.Jdot_qdot;
  if (ws.singular) {  // the kernel's pivot test: the report's eigen-based policies decide
    completeOperationalSpaceModel(kernel.name(), options, out);
    return;
  }
  out.Lambda_inv = ws.Lambda_inv;
  reportFactoredOperationalSpaceModel(kernel.name(), options, ws.Lambda, ws.Jbar, ws.N_T, ws.mu, ws.p, out);
}

#define OPSPACE_KERNEL_INSTANTIATE(N)                                                                                        \
  template void OperationalSpaceKernel::prepare<N>(KernelWorkspace<N>&, double) const;                                      \
  template void OperationalSpaceKernel::prepare<N>(ServoIO<N>&) const;                                                       \
  template void OperationalSpaceKernel::algebra<N>(KernelWorkspace<N>&) const;                                            \
  template void OperationalSpaceKernel::lambdaInverse<N>(const Eigen::Ref<const Eigen::VectorXd>&, KernelWorkspace<N>&) const; \
  template void OperationalSpaceKernel::update<N>(const Eigen::Ref<const Eigen::VectorXd>&,                                  \
                                                  const Eigen::Ref<const Eigen::VectorXd>&, KernelWorkspace<N>&) const;      \
  template void OperationalSpaceKernel::updateFrom<N>(const OperationalSpaceKernel&, const KernelWorkspace<N>&,              \
                                                      KernelWorkspace<N>&) const;                                            \
  template void OperationalSpaceKernel::inverseInertiaRecursive<N>(                                                          \
      const Eigen::Ref<const Eigen::VectorXd>&, KernelWorkspace<N>&,                                                         \
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6>&) const;                                  \
  template void OperationalSpaceKernel::updateCoefficients<N>(const Eigen::Ref<const Eigen::VectorXd>&, KernelWorkspace<N>&, \
                                                              ServoCoefficients<N>&) const;                                  \
  template void servo<N>(const ServoCoefficients<N>&, const Eigen::Ref<const Eigen::VectorXd>&, ServoIO<N>&);                \
  template void computeOperationalSpaceModel<N>(const OperationalSpaceKernel&, const Eigen::Ref<const Eigen::VectorXd>&,     \
                                                const Eigen::Ref<const Eigen::VectorXd>&, const OperationalSpaceOptions&,    \
                                                KernelWorkspace<N>&, OperationalSpaceModel&);                   \
  template void reportKernelUpdate<N>(const OperationalSpaceKernel&, const KernelWorkspace<N>&,                            \
                                      const OperationalSpaceOptions&, OperationalSpaceModel&);

OPSPACE_KERNEL_INSTANTIATE(8)
OPSPACE_KERNEL_INSTANTIATE(16)
OPSPACE_KERNEL_INSTANTIATE(64)

}  // namespace opspace

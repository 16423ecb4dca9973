#pragma once
// numpy <-> Eigen at the module's boundary. Every argument that carries numbers goes through
// these: a numpy array of a real dtype (float or integer, any memory order or strides, read-only
// or not) or a Python sequence of numbers. A wrong shape or length, a non-finite entry, or a
// dtype that is not real (bool, complex, object, strings) is an opspace.BadInput (a ValueError)
// naming the argument. Outputs are fresh C-contiguous float64 arrays owned by the caller.
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opspace/errors.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace opspace::python {

namespace py = pybind11;

/// A float64 array of `ndim` dimensions made from `obj` (a copy only where needed); throws
/// BadInput naming `what` for another dimension count or a dtype that is not real.
py::array_t<double> asFloatArray(const py::handle& obj, const std::string& what, int ndim);

/// A read-only view of a vector argument: the caller's float64 buffer itself when it is
/// contiguous (no copy: the per-call path of compute), else a checked copy. Keeps the array alive.
class VectorView {
 public:
  /// none_is_zero: None stands for a vector of zeros (qdot).
  VectorView(const py::handle& obj, const std::string& what, Eigen::Index size, bool none_is_zero = false);
  VectorView(const VectorView&) = delete;
  VectorView& operator=(const VectorView&) = delete;
  const Eigen::Map<const Eigen::VectorXd>& map() const { return *map_; }

 private:
  py::object keep_;
  Eigen::VectorXd copy_;
  std::optional<Eigen::Map<const Eigen::VectorXd>> map_;
};

/// A vector of `size` entries (any size when size < 0); finite unless allow_nonfinite.
Eigen::VectorXd vectorArg(const py::handle& obj, const std::string& what, Eigen::Index size = -1,
                          bool allow_nonfinite = false);
Eigen::Vector3d vector3Arg(const py::handle& obj, const std::string& what);
/// A rows x cols matrix (any count where negative); finite.
Eigen::MatrixXd matrixArg(const py::handle& obj, const std::string& what, Eigen::Index rows = -1,
                          Eigen::Index cols = -1);
/// A 3 x 3 rotation matrix (orthonormal to 1e-9, det +1).
Eigen::Matrix3d rotationArg(const py::handle& obj, const std::string& what);
/// An integer (Python int or numpy integer; not bool).
bool isIndex(const py::handle& obj);
std::string typeName(const py::handle& obj);
/// obj converted to T, or a BadInput naming `what` and the type it got.
template <class T>
T castArg(const py::handle& obj, const std::string& what) {
  try {
    return obj.cast<T>();
  } catch (const py::cast_error&) {
    throw BadInput(what + ": cannot use a " + typeName(obj) + " here");
  }
}
/// A finite number.
double finiteArg(double value, const std::string& what);
/// A list of non-negative indices below `limit`.
std::vector<int> indexListArg(const py::handle& obj, const std::string& what, int limit);

/// Fresh C-contiguous float64 arrays.
py::array_t<double> toNumpy(const Eigen::MatrixXd& m);
py::array_t<double> toNumpy(const Eigen::VectorXd& v);
py::array_t<double> toNumpy3(const Eigen::Vector3d& v);
py::array_t<double> toNumpy3x3(const Eigen::Matrix3d& m);

/// Rotation from roll, pitch, yaw (URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy);

}  // namespace opspace::python

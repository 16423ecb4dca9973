#include "convert.hpp"

#include <cmath>
#include <sstream>

#include <Eigen/Geometry>
#include <opspace/errors.hpp>

namespace opspace::python {

namespace {

std::string shapeText(const py::array& a) {
  std::ostringstream s;
  s << '(';
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}

}  // namespace

std::string typeName(const py::handle& obj) { return py::str(py::type::handle_of(obj).attr("__name__")); }

bool isIndex(const py::handle& obj) { return PyIndex_Check(obj.ptr()) && !PyBool_Check(obj.ptr()); }

py::array_t<double> asFloatArray(const py::handle& obj, const std::string& what, int ndim) {
  if (obj.is_none()) throw BadInput(what + ": expected an array of numbers, got None");
  py::array arr;
  if (py::isinstance<py::array>(obj)) {
    arr = py::reinterpret_borrow<py::array>(obj);
  } else {
    if (py::isinstance<py::str>(obj) || py::isinstance<py::bytes>(obj))
      throw BadInput(what + ": expected an array of numbers, got a " + typeName(obj));
    try {
      arr = py::array::ensure(obj);
    } catch (const py::error_already_set& e) {
      throw BadInput(what + ": not an array of numbers (" + std::string(e.what()) + ")");
    }
    if (!arr) {
      PyErr_Clear();
      throw BadInput(what + ": expected an array of numbers, got a " + typeName(obj));
    }
  }
  const char kind = arr.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw BadInput(what + ": expected real numbers, got an array of dtype " + std::string(py::str(arr.dtype())));
  if (arr.ndim() != ndim)
    throw BadInput(what + ": expected a " + std::to_string(ndim) + "-D array, got shape " + shapeText(arr));
  if (py::isinstance<py::array_t<double>>(arr)) return py::reinterpret_borrow<py::array_t<double>>(arr);
  return py::array_t<double>::ensure(arr);  // casts (integers, float32) and keeps any strides
}

Eigen::VectorXd vectorArg(const py::handle& obj, const std::string& what, Eigen::Index size, bool allow_nonfinite) {
  const py::array_t<double> a = asFloatArray(obj, what, 1);
  const auto r = a.unchecked<1>();
  if (size >= 0 && r.shape(0) != size)
    throw BadInput(what + ": expected " + std::to_string(size) + " entries, got " + std::to_string(r.shape(0)));
  Eigen::VectorXd v(r.shape(0));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    v[i] = r(i);
    if (!allow_nonfinite && !std::isfinite(v[i]))
      throw BadInput(what + "[" + std::to_string(i) + "] is " + (std::isnan(v[i]) ? "NaN" : "infinite") +
                     ": every entry must be finite");
  }
  return v;
}

VectorView::VectorView(const py::handle& obj, const std::string& what, Eigen::Index size, bool none_is_zero) {
  if (none_is_zero && obj.is_none()) {
    copy_ = Eigen::VectorXd::Zero(size);
    map_.emplace(copy_.data(), size);
    return;
  }
  if (py::isinstance<py::array_t<double>>(obj)) {
    const auto a = py::reinterpret_borrow<py::array_t<double>>(obj);
    if (a.ndim() == 1 && (a.strides(0) == sizeof(double) || a.shape(0) <= 1)) {
      if (a.shape(0) != size)
        throw BadInput(what + ": expected " + std::to_string(size) + " entries, got " + std::to_string(a.shape(0)));
      const double* p = a.data();
      for (Eigen::Index i = 0; i < size; ++i)
        if (!std::isfinite(p[i]))
          throw BadInput(what + "[" + std::to_string(i) + "] is " + (std::isnan(p[i]) ? "NaN" : "infinite") +
                         ": every entry must be finite");
      keep_ = a;
      map_.emplace(p, size);
      return;
    }
  }
  copy_ = vectorArg(obj, what, size);
  map_.emplace(copy_.data(), copy_.size());
}

Eigen::Vector3d vector3Arg(const py::handle& obj, const std::string& what) { return vectorArg(obj, what, 3); }

Eigen::MatrixXd matrixArg(const py::handle& obj, const std::string& what, Eigen::Index rows, Eigen::Index cols) {
  const py::array_t<double> a = asFloatArray(obj, what, 2);
  const auto r = a.unchecked<2>();
  if ((rows >= 0 && r.shape(0) != rows) || (cols >= 0 && r.shape(1) != cols))
    throw BadInput(what + ": expected shape (" + (rows >= 0 ? std::to_string(rows) : std::string("any")) + ", " +
                   (cols >= 0 ? std::to_string(cols) : std::string("any")) + "), got " + shapeText(a));
  Eigen::MatrixXd m(r.shape(0), r.shape(1));
  for (py::ssize_t i = 0; i < r.shape(0); ++i)
    for (py::ssize_t j = 0; j < r.shape(1); ++j) {
      m(i, j) = r(i, j);
      if (!std::isfinite(m(i, j)))
        throw BadInput(what + "[" + std::to_string(i) + ", " + std::to_string(j) + "] is " +
                       (std::isnan(m(i, j)) ? "NaN" : "infinite") + ": every entry must be finite");
    }
  return m;
}

Eigen::Matrix3d rotationArg(const py::handle& obj, const std::string& what) {
  const Eigen::Matrix3d R = matrixArg(obj, what, 3, 3);
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > 1e-9 || R.determinant() < 0)
    throw BadInput(what + ": not a rotation matrix (|R^T R - I|_max = " + std::to_string(orth) +
                   ", det = " + std::to_string(R.determinant()) + ")");
  return R;
}

double finiteArg(double value, const std::string& what) {
  if (!std::isfinite(value)) throw BadInput(what + " must be finite, got " + std::to_string(value));
  return value;
}

std::vector<int> indexListArg(const py::handle& obj, const std::string& what, int limit) {
  std::vector<int> out;
  try {
    for (const py::handle item : py::iter(obj)) {
      if (!isIndex(item)) throw BadInput(what + ": expected integer indices, got a " + typeName(item));
      const long long k = castArg<long long>(py::reinterpret_steal<py::object>(PyNumber_Index(item.ptr())), what);
      if (k < 0 || k >= limit)
        throw BadInput(what + ": index " + std::to_string(k) + " is outside [0, " + std::to_string(limit) + ")");
      out.push_back(static_cast<int>(k));
    }
  } catch (const py::error_already_set& e) {
    throw BadInput(what + ": expected a sequence of indices (" + std::string(e.what()) + ")");
  }
  return out;
}

py::array_t<double> toNumpy(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a.mutable_data(), m.rows(),
                                                                                      m.cols()) = m;
  return a;
}

py::array_t<double> toNumpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  Eigen::Map<Eigen::VectorXd>(a.mutable_data(), v.size()) = v;
  return a;
}

py::array_t<double> toNumpy3(const Eigen::Vector3d& v) { return toNumpy(Eigen::VectorXd(v)); }

py::array_t<double> toNumpy3x3(const Eigen::Matrix3d& m) { return toNumpy(Eigen::MatrixXd(m)); }

Eigen::Matrix3d rotationFromRpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace opspace::python

// The error hierarchy in Python: every opspace error becomes an exception carrying the C++
// message, in a hierarchy that mirrors <opspace/errors.hpp> and is also the standard one:
//
//   opspace.Error                      (Exception)
//   ├── opspace.BadInput               (also ValueError)      C++ BadInput, std::invalid_argument
//   │   └── opspace.ModelError                                 C++ ModelError (file:line: element)
//   ├── opspace.Singular               (also RuntimeError)    A not positive definite
//   ├── opspace.Unsupported            (also RuntimeError)    outside what a route covers
//   ├── opspace.IoError                (also OSError)         an output that could not be written
//   └── opspace.RepresentationSingularity (also RuntimeError) E(x) at a representation singularity
#include <opspace/dynamics/orientation_representation.hpp>
#include <opspace/errors.hpp>
#include <opspace/model/model_error.hpp>

#include "bind.hpp"

namespace opspace::python {

namespace {

PyObject* newException(py::module_& m, const char* name, std::initializer_list<PyObject*> bases, const char* doc) {
  py::tuple b(bases.size());
  size_t i = 0;
  for (PyObject* base : bases) b[i++] = py::reinterpret_borrow<py::object>(base);
  const std::string qualified = std::string("opspace.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, b.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::reinterpret_borrow<py::object>(type));
  return type;  // the module keeps a reference for the life of the process
}

}  // namespace

void bindErrors(py::module_& m) {
  static PyObject* error = newException(m, "Error", {PyExc_Exception},
                                        "Every error opspace raises on purpose (C++ opspace::Error).");
  static PyObject* bad_input = newException(m, "BadInput", {error, PyExc_ValueError},
                                            "Wrong input: a file, a field, an argument, a size or a value (NaN).");
  static PyObject* model_error = newException(m, "ModelError", {bad_input},
                                              "A robot description that cannot become a model (file:line: element: problem).");
  static PyObject* singular = newException(m, "Singular", {error, PyExc_RuntimeError},
                                           "A matrix that must be invertible is not (A not positive definite).");
  static PyObject* unsupported = newException(m, "Unsupported", {error, PyExc_RuntimeError},
                                              "Valid input outside what a route covers (the kernel on a closed chain).");
  static PyObject* io_error = newException(m, "IoError", {error, PyExc_OSError},
                                           "An output that could not be written, flushed, synced or renamed.");
  static PyObject* representation = newException(m, "RepresentationSingularity", {error, PyExc_RuntimeError},
                                                 "E(x) asked for where the orientation representation is singular.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ModelError& e) {
      PyErr_SetString(model_error, e.what());
    } catch (const BadInput& e) {
      PyErr_SetString(bad_input, e.what());
    } catch (const Singular& e) {
      PyErr_SetString(singular, e.what());
    } catch (const Unsupported& e) {
      PyErr_SetString(unsupported, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(io_error, e.what());
    } catch (const RepresentationSingularity& e) {
      PyErr_SetString(representation, e.what());
    } catch (const std::invalid_argument& e) {  // the lower layers' bad input
      PyErr_SetString(bad_input, e.what());
    }
  });
}

}  // namespace opspace::python

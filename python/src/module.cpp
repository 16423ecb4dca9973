// The Python module opspace._opspace (imported by the package opspace, python/opspace/__init__.py).
// Each part of the API registers its own bindings; the order matters only where a part adds
// methods to a class another part made (Model).
#include "bind.hpp"

PYBIND11_MODULE(_opspace, m) {
  m.doc() = "opspace: Khatib's operational space framework (C++ bindings; see the opspace package).";
  opspace::python::bindErrors(m);
  opspace::python::bindModel(m);
  opspace::python::bindBatch(m);
  opspace::python::bindOrientation(m);
  opspace::python::bindSystems(m);
  opspace::python::bindSimulation(m);
  opspace::python::bindStudies(m);
  opspace::python::bindBenchmark(m);
  opspace::python::bindView(m);
}

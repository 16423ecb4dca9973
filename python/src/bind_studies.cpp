// Studies from Python: run a spec as `opspace study run` does (the same run folder: samples.csv,
// manifest.json, chunks for resume); opspace.load_run (python/opspace/_runs.py) reads it back.
#include <pybind11/stl.h>

#include <opspace/studies/study_runner.hpp>
#include <opspace/studies/study_spec.hpp>

#include "bind.hpp"

namespace opspace::python {

void bindStudies(py::module_& m) {
  m.def("builtin_studies", &studies::builtinStudies, "The names of the shipped study specs.");
  m.def("resolve_study_spec", &studies::resolveStudySpec, py::arg("name_or_path"),
        "The spec file of a shipped study name, or the path itself.");
  m.def("_run_study",
        [](const std::string& spec_path, const std::string& out, const std::string& out_root, const std::string& run_id,
           long samples, int threads, const std::string& shard, const std::string& route, bool plots, bool quiet,
           const py::object& max_samples, const py::object& max_output_bytes) {
          const studies::StudySpec spec = studies::parseStudySpec(studies::resolveStudySpec(spec_path));
          studies::StudyRunOptions o;
          o.out = out;
          o.out_root = out_root;
          o.run_id = run_id;
          if (samples < 0) throw BadInput("samples must be >= 0 (0: the spec's)");
          o.samples = samples;
          if (threads < 0) throw BadInput("threads must be >= 0 (0: all cores)");
          o.threads = threads;
          std::tie(o.shard, o.shards) = studies::parseShard(shard);
          o.route = parseModelRoute(route);
          o.plots = plots;
          o.quiet = quiet;
          // None: the library's bound, as the CLI's default; anything but a number is a BadInput
          if (!max_samples.is_none()) o.max_samples = castArg<double>(max_samples, "max_samples");
          if (!max_output_bytes.is_none()) o.max_output_bytes = castArg<double>(max_output_bytes, "max_output_bytes");
          studies::StudyRunResult r;
          {
            py::gil_scoped_release release;
            r = studies::runStudy(spec, o);
          }
          py::dict d;
          d["folder"] = r.folder.string();
          d["samples"] = r.samples;
          d["computed"] = r.computed;
          d["resumed_chunks"] = r.resumed_chunks;
          d["damaged_chunks"] = r.damaged_chunks;
          d["already_complete"] = r.already_complete;
          return d;
        },
        py::arg("spec"), py::arg("out"), py::arg("out_root"), py::arg("run_id"), py::arg("samples"), py::arg("threads"),
        py::arg("shard"), py::arg("route"), py::arg("plots"), py::arg("quiet"),
        py::arg("max_samples") = py::none(), py::arg("max_output_bytes") = py::none());
}

}  // namespace opspace::python

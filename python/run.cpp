// quicksand.run: a scene run to its end exactly as `quicksand run` runs it (the same engine code,
// the same files, VTK snapshots where the module is built with VTK), with a Python callback every
// k steps that may read or change the state or stop the stage.
#include <pybind11/stl.h>

#include <exception>
#include <filesystem>
#include <iostream>
#include <optional>

#include "engine/protocol/runner.hpp"
#include "engine/protocol/run.hpp"
#include "python/bindings.hpp"
#include "python/interrupt.hpp"
#include "python/state.hpp"
#ifdef QUICKSAND_HAS_VTK
#include "export/run_snapshots.hpp"
#endif

namespace py = pybind11;

namespace quicksand::python {

namespace {

// The Python callback for one stage: called with the GIL and a lent state; an exception it raises
// stops the run (which writes its files) and is raised again once the run has returned. It holds
// the callable by pointer: the runner copies its options without the GIL, which must not touch
// Python reference counts.
class StageCallback {
 public:
  StageCallback(const py::object& callback, std::string stage, std::exception_ptr& error)
      : callback_(&callback), stage_(std::move(stage)), error_(&error) {}
  bool operator()(Simulation& s) const {
    py::gil_scoped_acquire acquire;
    try {
      Loan loan(s);
      const py::object answer = (*callback_)(loan.state(), stage_);
      return answer.is_none() || answer.cast<bool>();
    } catch (...) {
      *error_ = std::current_exception();
      return false;
    }
  }

 private:
  const py::object* callback_;
  std::string stage_;
  std::exception_ptr* error_;
};

struct NullBuffer : std::streambuf {
  int overflow(int c) override { return c; }
};

py::dict run_to_end(const Scene& scene, const std::string& out, const std::optional<std::string>& restart,
                    const std::optional<std::string>& from, bool overwrite, const py::object& callback,
                    std::int64_t every, bool quiet) {
  if (from && !scene.triaxial)
    throw SceneError(scene.path + ": from_run shears another run's compressed sample: expected a "
                     "triaxial scene ([compression] and [shear])");
  if (!callback.is_none() && every < 1)
    throw py::value_error("run: expected every >= 1 (steps between callbacks), got " + std::to_string(every));
  RunOptions options;
  options.out_dir = out;
  if (restart) options.restart = *restart;
  options.overwrite = overwrite;
#ifdef QUICKSAND_HAS_VTK
  vtk_export::RunSnapshots snapshots(options.out_dir, options.restart);
  snapshots.attach(options);
#endif
  std::exception_ptr error;
  if (!callback.is_none()) {
    const bool two_stages = scene.triaxial.has_value();
    options.outputs.callback = StageCallback(callback, two_stages ? "shear" : "run", error);
    options.compression_outputs.callback = StageCallback(callback, "compression", error);
    options.outputs.callback_interval = options.compression_outputs.callback_interval = every;
  }
  NullBuffer discard;
  std::ostream silent(&discard);
  std::ostream& log = quiet ? silent : std::cerr;
  Interrupt interrupt;
  options.stop = interrupt.watched();
  RunResult r;
  {
    py::gil_scoped_release release;
    r = quicksand::run(scene, options, from ? std::optional<std::filesystem::path>(*from) : std::nullopt, log);
  }
  if (error) std::rethrow_exception(error);
  interrupt.raise_if_requested();
  return py::dict(py::arg("outcome") = to_string(r.outcome), py::arg("message") = r.message,
                  py::arg("steps") = r.steps, py::arg("seconds") = r.seconds);
}

}  // namespace

void bind_run(py::module_& m) {
  m.def("run", &run_to_end, py::arg("scene"), py::arg("out"), py::kw_only(), py::arg("restart") = py::none(),
        py::arg("from_run") = py::none(), py::arg("overwrite") = false, py::arg("callback") = py::none(),
        py::arg("every") = 1000, py::arg("quiet") = false,
        "Runs the scene to its end into the run directory `out`, as `quicksand run SCENE -o OUT "
        "[--restart R] [--from RUN] [--overwrite]`; callback(simulation, stage) every `every` steps "
        "(stage 'compression' or 'shear' of a triaxial scene, else 'run'), False stops the stage "
        "(outcome 'stopped', resumable from its checkpoint). Returns outcome, message, steps, seconds");
}

}  // namespace quicksand::python

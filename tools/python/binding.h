#pragma once
// Shared by the Python module's two translation units (module.cc: errors, Scene, simulate, export;
// studies.cc: rom, invivo, the phantom). The module is a thin front end like the CLI: it converts
// arguments, calls the libraries with the GIL released, and hands the texts the libraries write
// (path.csv, run.json, ...) to the Python layer (jointsynth/__init__.py), which reads them by header.

#include <memory>
#include <optional>
#include <string>
#include <utility>

#include <pybind11/pybind11.h>

#include "sim/run/run_files.h"
#include "sim/scene/scene.h"
#include "voxel/base/error.h"

namespace jointsynth::python {

namespace py = pybind11;

/// An input Error on its way to Python: the module's translator raises it as jointsynth.Error (with
/// .file, .line, .field, .message; str() is the CLI's one line).
class InputErrorForPython : public std::exception {
 public:
  explicit InputErrorForPython(Error error) : error_(std::move(error)), what_(error_.ToString()) {}
  const Error& error() const { return error_; }
  const char* what() const noexcept override { return what_.c_str(); }

 private:
  Error error_;
  std::string what_;
};

[[noreturn]] inline void Raise(Error error) { throw InputErrorForPython(std::move(error)); }

/// The value, or Raise(its error).
template <class T>
T Take(Expected<T> e) {
  if (!e.ok()) Raise(e.error());
  return std::move(e).value();
}

/// `threads` as the CLI's --threads accepts it (tools/cli_util.h: 1 … 256 workers).
inline void CheckThreads(int threads) {
  if (threads < 1 || threads > 256)
    Raise(Error{"", 0, "threads", "expected 1 … 256 worker threads, got " + std::to_string(threads)});
}

/// A long call's link back to Python while it runs without the GIL: the progress callback and
/// Ctrl-C. Progress() and StopRequested() are called by the library's loops on the calling thread
/// between steps; each takes the GIL for the moment it needs. A callback that raises (a
/// KeyboardInterrupt included), or a signal whose handler raises (SIGINT's, in the main thread),
/// makes the next StopRequested() true; the call then ends after its current step (the run folder
/// consistent and resumable) and RethrowIfPending() raises the exception in Python.
class Interruptible {
 public:
  /// GIL held. `progress`: None, or a callable (done: int, total: int, message: str).
  explicit Interruptible(py::object progress) : progress_(std::move(progress)) {}
  ~Interruptible() {
    py::gil_scoped_acquire gil;
    progress_ = py::object();
    pending_.reset();
  }
  Interruptible(const Interruptible&) = delete;
  Interruptible& operator=(const Interruptible&) = delete;

  /// GIL released.
  void Progress(size_t done, size_t total, const std::string& message) {
    py::gil_scoped_acquire gil;
    if (pending_ || progress_.is_none()) return;
    try {
      progress_(done, total, message);
    } catch (py::error_already_set& e) {
      pending_ = std::move(e);
    }
  }
  /// GIL released.
  bool StopRequested() {
    py::gil_scoped_acquire gil;
    if (!pending_ && PyErr_CheckSignals() != 0) pending_ = py::error_already_set();
    return pending_.has_value();
  }
  /// GIL held: raises the pending exception, if any.
  void RethrowIfPending() {
    if (!pending_) return;
    py::error_already_set e = std::move(*pending_);
    pending_.reset();
    throw e;
  }

 private:
  py::object progress_;
  std::optional<py::error_already_set> pending_;
};

/// The module's scene: immutable once loaded, shared by the calls that use it.
struct PyScene {
  std::shared_ptr<const Scene> scene;
};

/// The run folder's texts of `steps` (what WriteRunFolder writes), for the Python Run: path.csv,
/// transforms.csv and run.json, in a dict {"path_csv", "transforms_csv", "run_json"}.
py::dict RunTexts(const Scene& scene, const std::vector<StepRecord>& steps, const RunInfo& info);

/// studies.cc's functions onto the module.
void DefineStudies(py::module_& m);

}  // namespace jointsynth::python

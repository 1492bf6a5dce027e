// bindings.h — what the afford Python module's source files share: errors as
// Python exceptions, NumPy views of C++ arrays, the GIL, and the scene results
// (an evaluation or a fused scene) that every read method works on.
// Only public headers (include/afford/...) are used (LAYOUT.md).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "afford/core/result.h"
#include "afford/hierarchy/engine.h"
#include "afford/hierarchy/hierarchy.h"
#include "afford/io/primitives_json.h"
#include "afford/sampling/sampling.h"

namespace afford::python {

namespace py = pybind11;

// afford's one-line error, raised in Python as afford.Error (a RuntimeError).
struct AffordError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

template <class T>
T Take(Result<T>&& r) {
  if (!r) throw AffordError(r.message());
  return std::move(r).value();
}
inline void Check(const Status& s) {
  if (!s) throw AffordError(s.message());
}

// Runs f() with the GIL released (long C++ calls: perception, evaluation,
// database). f must not touch Python objects.
template <class F>
auto WithoutGil(F&& f) {
  py::gil_scoped_release release;
  return f();
}

// A read-only NumPy array over `data` (no copy). NumPy keeps `owner` alive as
// the array's base, so the view stays valid as long as the array is used;
// the owner must never resize the memory (scene results are immutable).
template <class T>
py::array View(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}
template <class T>
py::array View(const std::vector<T>& v, py::handle owner) {
  return View(v.data(), {static_cast<py::ssize_t>(v.size())}, owner);
}

// A new (copied or computed) float32 array of the given shape.
inline py::array_t<float> NewFloats(std::vector<py::ssize_t> shape) {
  return py::array_t<float>(std::move(shape));
}

// What an evaluation and a fused scene have in common: per primitive, its
// sampling and its (fused) evaluation, under one hierarchy.
class SceneResult {
 public:
  virtual ~SceneResult() = default;
  virtual const hierarchy::Hierarchy& hierarchy() const = 0;
  virtual const io::PrimitiveScene& primitives() const = 0;
  virtual const std::string& robot() const = 0;
  virtual const sampling::Sampling& sampling(std::size_t i) const = 0;
  virtual const hierarchy::PrimitiveEvaluation& evaluation(std::size_t i) const = 0;
  std::size_t size() const { return primitives().primitives.size(); }

  // Index of primitive `id`; throws "primitive: 9 is not in the scene (ids: 1, 2)".
  std::size_t Index(int id) const;
  // Index of node `name`; throws "node: 'Hodl' is not a node of the hierarchy".
  int Node(const std::string& name) const;
};

// Module parts (one source file each).
void BindPrimitives(py::module_& m);  // module.cc: primitives, robots, perception
void BindScenes(py::module_& m);      // scene.cc: Scene, Evaluation, evaluate()
void BindMemory(py::module_& m);      // memory.cc: Memory, FusedScene

}  // namespace afford::python

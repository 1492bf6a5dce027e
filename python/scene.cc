// Scene results in Python: belief fields, poses, best poses and statistics of
// an evaluation or a fused scene (afford.Scene), and afford.evaluate().
#include <algorithm>
#include <memory>
#include <optional>

#include "afford/hierarchy/embodiment.h"
#include "afford/io/affordances_json.h"
#include "bindings.h"

namespace afford::python {

namespace {

using hierarchy::Level;

// A pose-level belief field b[N], d[N] of one node on one primitive; b and d
// are views into the scene result `owner`, u and e are computed.
struct FieldView {
  py::object owner;
  const belief::Field* field = nullptr;
  std::string node;
  int primitive = 0;
};

const SceneResult& Of(const py::object& self) { return self.cast<const SceneResult&>(); }

// The node's level, or an error when it is not one of `allowed`.
void RequireLevel(const SceneResult& s, int node, Level wanted, const char* what) {
  const auto& n = s.hierarchy().nodes()[static_cast<std::size_t>(node)];
  if (n.level != wanted)
    throw AffordError("node: '" + n.name + "' is " + std::string(hierarchy::ToString(n.level)) + "-level: " + what);
}

FieldView Field(const py::object& self, const std::string& name, int primitive) {
  const SceneResult& s = Of(self);
  const int node = s.Node(name);
  RequireLevel(s, node, Level::kPose, "field() is for pose-level nodes (A0-A2); see stats() and best()");
  const std::size_t i = s.Index(primitive);
  const auto& f = s.evaluation(i).fields[static_cast<std::size_t>(node)];
  if (f.size() != s.sampling(i).size() || f.size() == 0)
    throw AffordError("node: '" + name + "' was not evaluated on primitive " + std::to_string(primitive));
  return {self, &f, name, primitive};
}

// u = 1 − b − d (which = 'u') or E(a+) = b + u/2 (which = 'e') of n masses.
py::array_t<float> Derived(const float* b, const float* d, std::size_t n, char which) {
  auto a = NewFloats({static_cast<py::ssize_t>(n)});
  float* out = a.mutable_data();
  for (std::size_t k = 0; k < n; ++k) {
    const float u = 1.f - b[k] - d[k];
    out[k] = which == 'u' ? u : b[k] + 0.5f * u;
  }
  return a;
}

// Positions (N, 3) and rotations (N, 4, w x y z) of a sampling's poses (copies:
// positions are stored per contact and quaternions per component).
py::tuple Poses(const py::object& self, int primitive) {
  const SceneResult& s = Of(self);
  const auto& smp = s.sampling(s.Index(primitive));
  const auto n = static_cast<py::ssize_t>(smp.size());
  auto pos = NewFloats({n, 3}), rot = NewFloats({n, 4});
  float *p = pos.mutable_data(), *q = rot.mutable_data();
  for (std::size_t j = 0; j < smp.size(); ++j) {
    const std::size_t c = smp.contact_of(j);
    p[3 * j] = smp.cx[c], p[3 * j + 1] = smp.cy[c], p[3 * j + 2] = smp.cz[c];
    const auto qj = smp.Quaternion(j);
    std::copy(qj.begin(), qj.end(), q + 4 * j);
  }
  return py::make_tuple(pos, rot);
}

// One best pose or pair: primitive index, pose indices (j = i for poses), mass.
struct Best {
  std::size_t prim;
  std::uint32_t i, j;
  float b, d;
  float e() const { return b + 0.5f * (1.f - b - d); }
};

std::vector<Best> CollectBest(const SceneResult& s, int node, std::optional<int> primitive) {
  std::vector<std::size_t> prims;
  if (primitive) prims.push_back(s.Index(*primitive));
  else for (std::size_t i = 0; i < s.size(); ++i) prims.push_back(i);
  std::vector<Best> out;
  for (std::size_t i : prims) {
    const auto& ev = s.evaluation(i);
    for (const auto& p : ev.best_poses[static_cast<std::size_t>(node)]) out.push_back({i, p.index, p.index, p.b, p.d});
    for (const auto& p : ev.best_pairs[static_cast<std::size_t>(node)]) out.push_back({i, p.i, p.j, p.b, p.d});
  }
  std::stable_sort(out.begin(), out.end(), [](const Best& a, const Best& b) { return a.e() > b.e(); });
  return out;
}

// Writes position and rotation of pose `pose` of sampling `smp` at p and q.
void PoseAt(const sampling::Sampling& smp, std::uint32_t pose, float* p, float* q) {
  const std::size_t c = smp.contact_of(pose);
  p[0] = smp.cx[c], p[1] = smp.cy[c], p[2] = smp.cz[c];
  const auto qp = smp.Quaternion(pose);
  std::copy(qp.begin(), qp.end(), q);
}

// Best poses (pose-level: index (k,), position (k, 3), rotation (k, 4)) or
// pairs (pair-level: index (k, 2), position (k, 2, 3), rotation (k, 2, 4)),
// with primitive id, b, d and E, sorted by E(a+) descending.
py::dict BestArrays(const py::object& self, const std::string& name, std::optional<int> primitive) {
  const SceneResult& s = Of(self);
  const int node = s.Node(name);
  const Level level = s.hierarchy().nodes()[static_cast<std::size_t>(node)].level;
  if (level == Level::kPrimitive) RequireLevel(s, node, Level::kPose, "one value per primitive, see stats()");
  const auto best = CollectBest(s, node, primitive);
  const auto k = static_cast<py::ssize_t>(best.size());
  const bool pair = level == Level::kPair;
  const py::ssize_t m = pair ? 2 : 1;
  py::array_t<int> prim(k);
  py::array_t<std::uint32_t> index(pair ? std::vector<py::ssize_t>{k, 2} : std::vector<py::ssize_t>{k});
  auto b = NewFloats({k}), d = NewFloats({k}), e = NewFloats({k});
  auto pos = NewFloats(pair ? std::vector<py::ssize_t>{k, 2, 3} : std::vector<py::ssize_t>{k, 3});
  auto rot = NewFloats(pair ? std::vector<py::ssize_t>{k, 2, 4} : std::vector<py::ssize_t>{k, 4});
  for (py::ssize_t r = 0; r < k; ++r) {
    const Best& x = best[static_cast<std::size_t>(r)];
    const auto& smp = s.sampling(x.prim);
    prim.mutable_data()[r] = s.primitives().primitives[x.prim].id;
    b.mutable_data()[r] = x.b, d.mutable_data()[r] = x.d, e.mutable_data()[r] = x.e();
    for (py::ssize_t h = 0; h < m; ++h) {
      const std::uint32_t pose = h == 0 ? x.i : x.j;
      index.mutable_data()[r * m + h] = pose;
      PoseAt(smp, pose, pos.mutable_data() + 3 * (r * m + h), rot.mutable_data() + 4 * (r * m + h));
    }
  }
  py::dict out;
  out["primitive"] = prim, out["index"] = index, out["b"] = b, out["d"] = d, out["e"] = e;
  out["position"] = pos, out["rotation"] = rot;
  return out;
}

py::dict Stats(const py::object& self, const std::string& name, int primitive) {
  const SceneResult& s = Of(self);
  const auto node = static_cast<std::size_t>(s.Node(name));
  const auto& ev = s.evaluation(s.Index(primitive));
  const Level level = s.hierarchy().nodes()[node].level;
  const auto& st = ev.stats[node];
  py::dict d;
  d["level"] = std::string(hierarchy::ToString(level));
  d["evaluated"] = static_cast<bool>(ev.evaluated[node]);
  d["count"] = st.count, d["mean_e"] = st.mean_e(), d["max_e"] = st.max_e, d["above_half"] = st.above_half;
  if (level == Level::kPrimitive) d["b"] = ev.primitive_values[node].b, d["d"] = ev.primitive_values[node].d;
  return d;
}

void BindField(py::module_& m) {
  py::class_<FieldView>(m, "Field", "A pose-level belief field of one node on one primitive.")
      .def_property_readonly("b", [](const FieldView& f) { return View(f.field->b, f.owner); },
                             "(N,) float32 belief m(a+) (a read-only view, no copy)")
      .def_property_readonly("d", [](const FieldView& f) { return View(f.field->d, f.owner); },
                             "(N,) float32 disbelief m(a-) (a read-only view, no copy)")
      .def_property_readonly("u", [](const FieldView& f) {
        return Derived(f.field->b.data(), f.field->d.data(), f.field->size(), 'u');
      }, "(N,) float32 uncertainty 1 - b - d (computed)")
      .def_property_readonly("e", [](const FieldView& f) {
        return Derived(f.field->b.data(), f.field->d.data(), f.field->size(), 'e');
      }, "(N,) float32 expected probability E(a+) = b + u/2 (computed)")
      .def_readonly("node", &FieldView::node)
      .def_readonly("primitive", &FieldView::primitive)
      .def("__len__", [](const FieldView& f) { return f.field->size(); });
}

void BindSceneBase(py::module_& m) {
  py::class_<SceneResult>(m, "Scene", "Belief of every primitive of a scene (an Evaluation or a FusedScene).")
      .def("__len__", &SceneResult::size)
      .def_property_readonly("robot", &SceneResult::robot)
      .def_property_readonly("primitives", &SceneResult::primitives, py::return_value_policy::reference_internal)
      .def_property_readonly("primitive_ids", [](const SceneResult& s) {
        std::vector<int> ids;
        for (const auto& p : s.primitives().primitives) ids.push_back(p.id);
        return ids;
      })
      .def_property_readonly("nodes", [](const SceneResult& s) {
        std::vector<std::string> n;
        for (const auto& x : s.hierarchy().nodes()) n.push_back(x.name);
        return n;
      }, "every node of the hierarchy, in evaluation order")
      .def_property_readonly("affordances", [](const SceneResult& s) {
        std::vector<std::string> n;
        for (Level l : {Level::kPose, Level::kPair})
          for (int k : s.hierarchy().Affordances(l)) n.push_back(s.hierarchy().nodes()[static_cast<std::size_t>(k)].name);
        return n;
      }, "affordance nodes: pose-level (A0-A2), then pair-level (A3-A6)")
      .def("level", [](const SceneResult& s, const std::string& name) {
        return std::string(hierarchy::ToString(s.hierarchy().nodes()[static_cast<std::size_t>(s.Node(name))].level));
      }, py::arg("node"), "'primitive', 'pose' or 'pair'")
      .def("samples", [](const SceneResult& s, int primitive) { return s.sampling(s.Index(primitive)).size(); },
           py::arg("primitive"), "number of sampled poses N of a primitive")
      .def("field", &Field, py::arg("node"), py::arg("primitive"), "the (N,) belief field of a pose-level node")
      .def("poses", &Poses, py::arg("primitive"), "(positions (N, 3), rotations (N, 4) w x y z), float32")
      .def("best", &BestArrays, py::arg("node"), py::arg("primitive") = py::none(),
           "best poses (or pairs) as arrays, sorted by E(a+); primitive None: every primitive")
      .def("stats", &Stats, py::arg("node"), py::arg("primitive"),
           "count, mean_e, max_e, above_half (and b, d for primitive-level nodes)");
}

// afford.evaluate(): the hierarchy over every primitive (EvaluateScene).
class EvaluationResult : public SceneResult {
 public:
  std::unique_ptr<hierarchy::Hierarchy> h;
  hierarchy::Embodiment embodiment;
  io::PrimitiveScene scene;
  hierarchy::SceneEvaluation eval;

  const hierarchy::Hierarchy& hierarchy() const override { return *h; }
  const io::PrimitiveScene& primitives() const override { return scene; }
  const std::string& robot() const override { return embodiment.name; }
  const sampling::Sampling& sampling(std::size_t i) const override { return eval.samplings[i]; }
  const hierarchy::PrimitiveEvaluation& evaluation(std::size_t i) const override { return eval.results[i]; }
};

struct EvaluateArgs {
  std::string robot, hierarchy;
  hierarchy::EvaluationOptions options;
};

std::unique_ptr<EvaluationResult> Evaluate(const io::PrimitiveScene& scene, const EvaluateArgs& a) {
  if (scene.primitives.empty()) throw AffordError("primitives: no primitives to evaluate");
  auto r = std::make_unique<EvaluationResult>();
  r->h = std::make_unique<hierarchy::Hierarchy>(
      Take(a.hierarchy.empty() ? hierarchy::Hierarchy::LoadDefault() : hierarchy::Hierarchy::Load(a.hierarchy)));
  r->embodiment = Take(hierarchy::LoadEmbodiment(a.robot));
  r->scene = scene;
  hierarchy::EvaluationOptions o = a.options;
  for (int k = 0; k < 3; ++k) o.up[k] = scene.up[k];
  Check(o.Validate());
  r->eval = Take(WithoutGil([&] { return hierarchy::EvaluateScene(*r->h, r->embodiment, r->scene.primitives, o); }));
  return r;
}

void BindEvaluation(py::module_& m) {
  py::class_<EvaluationResult, SceneResult>(m, "Evaluation", "The hierarchy evaluated on a scene (visual evidence).")
      .def("table", [](const EvaluationResult& r, const std::vector<std::string>& columns) {
        return io::FormatAffordanceTable(*r.h, r.scene, r.eval, columns);
      }, py::arg("columns") = std::vector<std::string>{}, "the primitive x affordance table of afford evaluate")
      .def("summary_json", [](const EvaluationResult& r) { return io::AffordanceSummaryJson(*r.h, r.scene, r.eval); },
           "the afford.affordances/1 summary")
      .def_property_readonly("total_poses", [](const EvaluationResult& r) { return r.eval.total_poses(); })
      .def_property_readonly("times", [](const EvaluationResult& r) {
        py::dict d;
        d["sampling_ms"] = r.eval.sampling_ms, d["evaluation_ms"] = r.eval.evaluation_ms;
        d["extents_ms"] = r.eval.extents_ms, d["unimanual_ms"] = r.eval.unimanual_ms;
        d["bimanual_ms"] = r.eval.bimanual_ms;
        return d;
      });
  m.def("evaluate", [](const py::object& primitives, const std::string& robot, const std::string& hierarchy,
                       const std::vector<std::string>& only, bool bimanual, double step, int rotations, int best,
                       int threads) {
    EvaluateArgs a{robot, hierarchy, {}};
    a.options.only = only;
    a.options.bimanual = bimanual;
    a.options.sampling.step = step;
    a.options.sampling.rotations = rotations;
    a.options.best = best;
    a.options.threads = threads;
    if (py::isinstance<io::PrimitiveScene>(primitives)) return Evaluate(primitives.cast<const io::PrimitiveScene&>(), a);
    const std::string path = py::str(py::module_::import("os").attr("fspath")(primitives));
    return Evaluate(Take(io::ReadPrimitivesFile(path)), a);
  }, py::arg("primitives"), py::arg("robot") = "armar3", py::kw_only(), py::arg("hierarchy") = "",
     py::arg("only") = std::vector<std::string>{}, py::arg("bimanual") = true, py::arg("step") = 0.025,
     py::arg("rotations") = 16, py::arg("best") = 5, py::arg("threads") = 0,
     "Evaluates the hierarchy (default: the shipped whole-body one) for a robot on Primitives or a\n"
     "primitives JSON path. only: just these nodes and what they use; threads 0: all cores.");
}

}  // namespace

void BindScenes(py::module_& m) {
  BindField(m);
  BindSceneBase(m);
  BindEvaluation(m);
}

}  // namespace afford::python

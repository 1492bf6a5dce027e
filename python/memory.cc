// The observation memory in Python: afford.Memory (scenes, observations,
// rebuilding the fused belief from the log) and afford.FusedScene with the
// next validation pose (memory/memory.h, memory/next_validation.h).
#include <memory>
#include <mutex>

#include "afford/fusion/fusion.h"
#include "afford/memory/memory.h"
#include "afford/memory/next_validation.h"
#include "bindings.h"

namespace afford::python {

namespace {

// A scene loaded from the memory with its fused belief rebuilt from the log.
class FusedResult : public SceneResult {
 public:
  explicit FusedResult(memory::LoadedScene s, std::int64_t id) : loaded(std::move(s)), scene_id(id) {}
  memory::LoadedScene loaded;
  std::int64_t scene_id = 0;

  const hierarchy::Hierarchy& hierarchy() const override { return loaded.fused.hierarchy(); }
  const io::PrimitiveScene& primitives() const override { return loaded.primitives; }
  const std::string& robot() const override { return loaded.fused.evaluator().robot().name; }
  const sampling::Sampling& sampling(std::size_t i) const override { return loaded.fused.sampling(i); }
  const hierarchy::PrimitiveEvaluation& evaluation(std::size_t i) const override {
    return loaded.fused.evaluation(i);
  }
};

// One SQLite connection; the mutex serialises the calls that run without the GIL.
class MemoryHandle {
 public:
  MemoryHandle(const std::string& path, bool create, bool read_only) {
    memory::Memory::Options o;
    o.create = create;
    o.read_only = read_only;
    mem_ = std::make_unique<memory::Memory>(Take(memory::Memory::Open(path, o)));
  }
  // Runs f(memory) without the GIL, one call at a time.
  template <class F>
  auto Call(F&& f) {
    return WithoutGil([&] {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!mem_) throw AffordError("memory: closed");
      return f(*mem_);
    });
  }
  void Close() {
    std::lock_guard<std::mutex> lock(mutex_);
    mem_.reset();
  }

 private:
  std::mutex mutex_;
  std::unique_ptr<memory::Memory> mem_;
};

// "success" / True → (1, 0), "failure" / False → (0, 1), or a pair (b0, d0).
belief::Mass Outcome(const py::object& o) {
  if (py::isinstance<py::bool_>(o)) return o.cast<bool>() ? fusion::kSuccess : fusion::kFailure;
  if (py::isinstance<py::str>(o)) {
    const auto s = o.cast<std::string>();
    if (s == "success") return fusion::kSuccess;
    if (s == "failure") return fusion::kFailure;
    throw AffordError("outcome: expected 'success', 'failure' or (b0, d0), got '" + s + "'");
  }
  const auto v = o.cast<std::vector<float>>();
  if (v.size() != 2) throw AffordError("outcome: expected 'success', 'failure' or (b0, d0)");
  return {v[0], v[1]};
}

template <std::size_t K>
std::array<float, K> Fixed(const py::object& o, const char* field) {
  const auto v = o.cast<std::vector<float>>();
  if (v.size() != K) throw AffordError(std::string(field) + ": expected " + std::to_string(K) + " numbers");
  std::array<float, K> a;
  std::copy(v.begin(), v.end(), a.begin());
  return a;
}

// A selective observation at (position, rotation), or on the whole primitive
// when neither is given.
fusion::Observation MakeObservation(const std::string& affordance, int primitive, const py::object& position,
                                    const py::object& rotation, const py::object& outcome, float eta,
                                    const std::string& source, const std::string& action) {
  fusion::Observation o;
  o.affordance = affordance;
  o.primitive_id = primitive;
  if (position.is_none() != rotation.is_none()) throw AffordError("observation: give both position and rotation, or neither");
  if (position.is_none()) {
    o.kind = fusion::ObservationKind::kRegion;  // region shape kPrimitive: the whole primitive
  } else {
    o.pose.t = Fixed<3>(position, "position");
    o.pose.q = Fixed<4>(rotation, "rotation");
  }
  o.outcome = Outcome(outcome);
  o.eta = eta;
  o.source = Take(fusion::SourceFromString(source));
  o.action = action;
  return o;
}

py::object Json(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

py::dict SceneSummary(const memory::SceneSummary& s) {
  py::dict d;
  d["id"] = s.id, d["name"] = s.name, d["robot"] = s.robot, d["created"] = s.created;
  d["primitives"] = s.primitives, d["observations"] = s.observations, d["actions"] = s.actions;
  return d;
}

std::int64_t AddScene(MemoryHandle& m, const py::object& primitives, const std::string& robot,
                      const std::string& hierarchy, const std::string& name, double step, int rotations) {
  const std::string text = py::isinstance<io::PrimitiveScene>(primitives)
                               ? io::WritePrimitives(primitives.cast<const io::PrimitiveScene&>())
                               : primitives.cast<std::string>();
  sampling::Options so;
  so.step = step;
  so.rotations = rotations;
  Check(so.Validate());
  auto rec = Take(WithoutGil([&] { return memory::MakeSceneRecord(text, "primitives", robot, hierarchy, so, name); }));
  return Take(m.Call([&](memory::Memory& mem) { return mem.AddScene(rec); }));
}

std::unique_ptr<FusedResult> LoadScene(MemoryHandle& m, std::int64_t scene, int threads, bool bimanual) {
  fusion::FusedScene::Options fo;
  fo.evaluation.threads = threads;
  fo.evaluation.bimanual = bimanual;
  Check(fo.Validate());
  auto loaded = Take(m.Call([&](memory::Memory& mem) { return memory::LoadScene(mem, scene, fo); }));
  return std::make_unique<FusedResult>(std::move(loaded), scene);
}

void BindMemoryClass(py::module_& m) {
  py::class_<MemoryHandle>(m, "Memory", "The observation memory, an SQLite file (docs/MEMORY.md).")
      .def(py::init<const std::string&, bool, bool>(), py::arg("path"), py::kw_only(), py::arg("create") = true,
           py::arg("read_only") = false)
      .def("close", &MemoryHandle::Close)
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](MemoryHandle& h, py::args) { h.Close(); })
      .def("add_scene", &AddScene, py::arg("primitives"), py::arg("robot") = "armar3", py::kw_only(),
           py::arg("hierarchy") = "", py::arg("name") = "", py::arg("step") = 0.025, py::arg("rotations") = 16,
           "Stores a scene (Primitives or primitives JSON text); returns its id.")
      .def("scenes", [](MemoryHandle& h) {
        auto v = Take(h.Call([](memory::Memory& mem) { return mem.Scenes(); }));
        py::list l;
        for (const auto& s : v) l.append(SceneSummary(s));
        return l;
      })
      .def("add_observation", [](MemoryHandle& h, std::int64_t scene, const std::string& affordance, int primitive,
                                 const py::object& position, const py::object& rotation, const py::object& outcome,
                                 float eta, const std::string& source, const std::string& action) {
        const auto o = MakeObservation(affordance, primitive, position, rotation, outcome, eta, source, action);
        return Take(h.Call([&](memory::Memory& mem) { return mem.AddObservation(scene, o); }));
      }, py::arg("scene"), py::arg("affordance"), py::arg("primitive"), py::kw_only(),
         py::arg("position") = py::none(), py::arg("rotation") = py::none(), py::arg("outcome") = "success",
         py::arg("eta") = fusion::kEtaValidation, py::arg("source") = "validation", py::arg("action") = "",
         "Appends a selective observation at (position (3,), rotation (4,) w x y z), or one on the\n"
         "whole primitive without them; outcome 'success', 'failure' or (b0, d0). Returns its id.")
      .def("add_observation_json", [](MemoryHandle& h, std::int64_t scene, const std::string& text) {
        const auto o = Take(memory::ObservationFromJson(text, "observation"));
        return Take(h.Call([&](memory::Memory& mem) { return mem.AddObservation(scene, o); }));
      }, py::arg("scene"), py::arg("json"), "Appends an observation given as JSON (any kind, docs/MEMORY.md).")
      .def("observations", [](MemoryHandle& h, std::int64_t scene) {
        auto log = Take(h.Call([&](memory::Memory& mem) { return mem.Observations(scene); }));
        py::list l;
        for (const auto& o : log) l.append(Json(memory::ObservationToJson(o)));
        return l;
      }, py::arg("scene"), "The scene's log, oldest first, as dicts (the JSON form).")
      .def("export", [](MemoryHandle& h) { return Take(h.Call([](memory::Memory& mem) { return mem.Export(); })); },
           "The whole memory as afford.memory/1 JSON text.")
      .def("load_scene", &LoadScene, py::arg("scene"), py::kw_only(), py::arg("threads") = 0,
           py::arg("bimanual") = true, "The scene with its fused belief rebuilt from the log.");
}

py::dict NextValidation(const FusedResult& f, const std::string& affordance, int primitive,
                        const std::string& strategy, std::uint64_t seed, double top_fraction) {
  memory::NextValidationOptions o;
  o.affordance = affordance;
  o.primitive_id = primitive;
  o.seed = seed;
  const auto strat = selection::StrategyFromString(strategy);
  if (!strat) throw AffordError("strategy: unknown strategy '" + strategy + "' (expected paper, boundary or spread)");
  o.selection.strategy = *strat;
  o.selection.top_fraction = top_fraction;
  auto r = Take(WithoutGil([&] { return memory::ChooseNextValidation(f.loaded.fused, f.loaded.log, o); }));
  py::dict d;
  d["primitive"] = r.primitive_id, d["pose"] = r.pose, d["contact"] = r.contact, d["rotation_index"] = r.rotation;
  d["kind"] = std::string(sampling::ToString(r.kind));
  d["position"] = py::array_t<float>(3, r.X_WE.t.data()), d["rotation"] = py::array_t<float>(4, r.X_WE.q.data());
  const auto& c = r.choice;
  d["b"] = c.b, d["d"] = c.d, d["u"] = c.u, d["e"] = c.b + 0.5 * c.u, d["score"] = c.score;
  d["pool"] = c.pool, d["reason"] = c.reason;
  d["candidates"] = r.candidates, d["validated"] = r.validated;
  return d;
}

void BindFusedScene(py::module_& m) {
  py::class_<FusedResult, SceneResult>(m, "FusedScene", "A scene from the memory, belief fused with its log.")
      .def_readonly("scene_id", &FusedResult::scene_id)
      .def_property_readonly("observations", [](const FusedResult& f) { return f.loaded.log.size(); })
      .def_property_readonly("warnings", [](const FusedResult& f) { return f.loaded.warnings; })
      .def_property_readonly("times", [](const FusedResult& f) {
        py::dict d;
        d["read_ms"] = f.loaded.read_ms, d["fuse_ms"] = f.loaded.fuse_ms;
        return d;
      })
      .def("next_validation", &NextValidation, py::arg("affordance"), py::kw_only(), py::arg("primitive") = 0,
           py::arg("strategy") = "paper", py::arg("seed") = 1, py::arg("top_fraction") = 0.25,
           "Where to validate a pose-level affordance next (afford validate-next): a dict with the\n"
           "primitive, pose index, position (3,), rotation (4,), b, d, u, e, score and reason.");
}

}  // namespace

void BindMemory(py::module_& m) {
  BindMemoryClass(m);
  BindFusedScene(m);
}

}  // namespace afford::python

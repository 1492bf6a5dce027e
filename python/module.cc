// The afford Python module: errors, robots, primitives and perception
// (docs/PYTHON.md). Scenes are in scene.cc, the memory in memory.cc.
#include <cmath>
#include <optional>
#include <sstream>

#include "afford/hierarchy/embodiment.h"
#include "afford/perception/cloud.h"
#include "afford/perception/pipeline.h"
#include "afford/perception/preset.h"
#include "bindings.h"

namespace afford::python {

namespace {

// Perception of one cloud, with its primitives as a Primitives value.
struct PerceptionResult {
  perception::Perception per;
  io::PrimitiveScene primitives;
  std::size_t points = 0, dropped = 0;
  std::string note;
};

// A pose as perception::ParsePose reads it: a string, or 7 / 16 numbers.
perception::RigidPose PoseArg(const py::handle& pose) {
  if (py::isinstance<py::str>(pose)) return Take(perception::ParsePose(pose.cast<std::string>()));
  std::ostringstream s;
  s.precision(17);
  for (const auto& x : pose) s << x.cast<double>() << ' ';
  return Take(perception::ParsePose(s.str()));
}

// An (N, 3) or (H, W, 3) float array as a cloud (the latter organized).
perception::Cloud CloudFromArray(const py::array& input, const std::optional<perception::RigidPose>& pose) {
  auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(input);
  if (!a || !((a.ndim() == 2 || a.ndim() == 3) && a.shape(a.ndim() - 1) == 3))
    throw AffordError("points: expected an (N, 3) or (H, W, 3) array of x, y, z in metres");
  perception::Cloud c;
  c.source = "<array>";
  c.height = a.ndim() == 3 ? static_cast<int>(a.shape(0)) : 1;
  c.width = static_cast<int>(a.size() / 3 / c.height);
  if (pose) c.X_WS = *pose;
  const float* p = a.data();
  c.points.resize(a.size() / 3);
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const Eigen::Vector3f q(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
    if (q.allFinite()) {
      c.points[i] = (c.X_WS * q.cast<double>()).cast<float>();
    } else {
      c.points[i].setConstant(std::nanf(""));
      ++c.dropped;
    }
  }
  if (c.points.empty()) throw AffordError("points: empty cloud (0 points)");
  if (c.dropped == c.points.size()) throw AffordError("points: no finite points");
  return c;
}

perception::Cloud LoadCloud(const py::object& path, const std::optional<perception::RigidPose>& X_WS) {
  const std::string p = py::str(py::module_::import("os").attr("fspath")(path));
  perception::LoadOptions lo;
  lo.pose = X_WS;
  return Take(WithoutGil([&] { return perception::LoadCloud(p, lo); }));
}

PerceptionResult Perceive(const py::object& cloud, const std::string& preset, const py::object& up,
                          const py::object& pose, int threads) {
  auto opt = Take(perception::LoadPresetByName(preset));
  if (!up.is_none()) {
    auto v = up.cast<std::vector<double>>();
    if (v.size() != 3) throw AffordError("up: expected 3 numbers");
    opt.up = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (threads >= 0) opt.threads = threads;
  Check(opt.Validate());
  std::optional<perception::RigidPose> X_WS;
  if (!pose.is_none()) X_WS = PoseArg(pose);
  perception::Cloud loaded;
  const perception::Cloud* c = &loaded;
  if (py::isinstance<perception::Cloud>(cloud)) {
    if (X_WS) throw AffordError("pose: a loaded Cloud already has its pose (give it to load_cloud)");
    c = &cloud.cast<const perception::Cloud&>();
  } else if (py::isinstance<py::str>(cloud) || py::hasattr(cloud, "__fspath__")) {
    loaded = LoadCloud(cloud, X_WS);
  } else {
    loaded = CloudFromArray(py::array::ensure(cloud), X_WS);
  }
  PerceptionResult r;
  r.points = c->size();
  r.dropped = c->dropped;
  r.per = Take(WithoutGil([&] { return perception::Perceive(*c, opt, &r.note); }));
  r.primitives.up = r.per.up;
  r.primitives.primitives = r.per.primitives;
  r.primitives.names.assign(r.per.primitives.size(), "");
  return r;
}

py::array Vec3Array(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (int k = 0; k < 3; ++k) a.mutable_at(k) = v[k];
  return a;
}

void BindPrimitiveScene(py::module_& m) {
  py::class_<io::PrimitiveScene>(m, "Primitives",
                                 "Geometric primitives of a scene (afford.primitives/1, SPEC §9).")
      .def("__len__", [](const io::PrimitiveScene& s) { return s.primitives.size(); })
      .def_property_readonly("ids", [](const io::PrimitiveScene& s) {
        std::vector<int> ids;
        for (const auto& p : s.primitives) ids.push_back(p.id);
        return ids;
      })
      .def_property_readonly("types", [](const io::PrimitiveScene& s) {
        std::vector<std::string> t;
        for (const auto& p : s.primitives) t.emplace_back(geometry::ToString(p.type()));
        return t;
      })
      .def_readonly("names", &io::PrimitiveScene::names, "names (\"\" when unnamed)")
      .def_property_readonly("up", [](const io::PrimitiveScene& s) { return Vec3Array(s.up); },
                             "world up vector (3,)")
      .def_property_readonly("extents", [](const io::PrimitiveScene& s) {
        py::array_t<double> a({static_cast<py::ssize_t>(s.primitives.size()), py::ssize_t{3}});
        for (std::size_t i = 0; i < s.primitives.size(); ++i)
          for (int k = 0; k < 3; ++k) a.mutable_at(i, k) = s.primitives[i].box.extents[k];
        return a;
      }, "(P, 3) edge lengths of each primitive's object-aligned box (m)")
      .def("to_json", &io::WritePrimitives, "the afford.primitives/1 text")
      .def("save", [](const io::PrimitiveScene& s, const std::string& path) {
        Check(io::WritePrimitivesFile(s, path));
      }, py::arg("path"))
      .def("__repr__", [](const io::PrimitiveScene& s) {
        return "<afford.Primitives: " + std::to_string(s.primitives.size()) + " primitives>";
      });
  m.def("load_primitives", [](const std::string& path) { return Take(io::ReadPrimitivesFile(path)); },
        py::arg("path"), "Reads a primitives JSON file (afford.primitives/1).");
  m.def("parse_primitives",
        [](const std::string& text, const std::string& source) { return Take(io::ParsePrimitives(text, source)); },
        py::arg("text"), py::arg("source") = "<text>", "Parses primitives JSON text; errors name `source`.");
}

void BindCloud(py::module_& m) {
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "points must be packed x, y, z");
  py::class_<perception::Cloud>(m, "Cloud", "A point cloud as loaded from a PCD or PLY file (world frame, m).")
      .def_property_readonly("points", [](py::object self) {
        const auto& c = self.cast<const perception::Cloud&>();
        std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(c.size()), 3};
        if (c.organized()) shape = {c.height, c.width, 3};
        return View(c.points.empty() ? nullptr : c.points[0].data(), shape, self);
      }, "(N, 3), or (H, W, 3) when organized, float32 p_W; NaN where invalid (a view)")
      .def_property_readonly("rgb", [](py::object self) -> py::object {
        const auto& c = self.cast<const perception::Cloud&>();
        if (!c.has_rgb()) return py::none();
        return View(c.rgb, self);
      }, "(N,) uint32 0x00RRGGBB, or None (a view)")
      .def_property_readonly("labels", [](py::object self) -> py::object {
        const auto& c = self.cast<const perception::Cloud&>();
        if (!c.has_labels()) return py::none();
        return View(c.labels, self);
      }, "(N,) int32 label field, or None (a view)")
      .def_readonly("source", &perception::Cloud::source)
      .def_readonly("width", &perception::Cloud::width)
      .def_readonly("height", &perception::Cloud::height)
      .def_readonly("dropped", &perception::Cloud::dropped, "non-finite points (stored as NaN)")
      .def_property_readonly("organized", &perception::Cloud::organized)
      .def("__len__", &perception::Cloud::size);
  m.def("load_cloud", [](const py::object& path, const py::object& pose) {
    return LoadCloud(path, pose.is_none() ? std::nullopt : std::optional(PoseArg(pose)));
  }, py::arg("path"), py::kw_only(), py::arg("pose") = py::none(),
     "Loads a .pcd or .ply file; pose: sensor-to-world X_WS instead of the file's viewpoint.");
}

void BindPerception(py::module_& m) {
  py::class_<PerceptionResult>(m, "Perception", "Segments and primitives of one cloud (S1–S3).")
      .def_property_readonly("primitives", [](const PerceptionResult& r) -> const io::PrimitiveScene& {
        return r.primitives;
      }, py::return_value_policy::reference_internal)
      .def_property_readonly("segment_of_point", [](py::object self) {
        return View(self.cast<const PerceptionResult&>().per.segment_of_point, self);
      }, "(N,) int32 segment id of each input point, -1 none (a view)")
      .def_property_readonly("primitive_of_point", [](py::object self) {
        return View(self.cast<const PerceptionResult&>().per.primitive_of_point, self);
      }, "(N,) int32 index into primitives of each input point, -1 none (a view)")
      .def_property_readonly("segments", [](const PerceptionResult& r) { return r.per.segments; })
      .def_property_readonly("processed_points", [](const PerceptionResult& r) { return r.per.processed_points; })
      .def_readonly("points", &PerceptionResult::points, "input points")
      .def_readonly("dropped", &PerceptionResult::dropped, "non-finite input points")
      .def_readonly("note", &PerceptionResult::note, "e.g. the segmentation fallback taken")
      .def_property_readonly("up", [](const PerceptionResult& r) { return Vec3Array(r.per.up); })
      .def_property_readonly("times", [](const PerceptionResult& r) {
        const auto& t = r.per.times;
        py::dict d;
        d["preprocess_ms"] = t.preprocess_ms;
        d["segment_ms"] = t.segment_ms;
        d["primitives_ms"] = t.primitives_ms;
        d["total_ms"] = t.total_ms();
        return d;
      });
  m.def("perceive", &Perceive, py::arg("cloud"), py::kw_only(), py::arg("preset") = "default",
        py::arg("up") = py::none(), py::arg("pose") = py::none(), py::arg("threads") = -1,
        "Perception (S1–S3) of a cloud: a Cloud, a .pcd/.ply path, or an (N, 3) or (H, W, 3) (organized)\n"
        "array of x, y, z in metres (NaN rows are invalid points). preset: a shipped preset name\n"
        "or a preset file; up: world up (default: auto); pose: sensor-to-world X_WS as\n"
        "'tx ty tz qw qx qy qz' or 7 / 16 numbers; threads: -1 the preset's, 0 all cores.");
}

}  // namespace

std::size_t SceneResult::Index(int id) const {
  const auto& ps = primitives().primitives;
  std::string ids;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps[i].id == id) return i;
    ids += (i ? ", " : "") + std::to_string(ps[i].id);
  }
  throw AffordError("primitive: " + std::to_string(id) + " is not in the scene (ids: " + ids + ")");
}

int SceneResult::Node(const std::string& name) const {
  const int k = hierarchy().Find(name);
  if (k < 0) throw AffordError("node: '" + name + "' is not a node of the hierarchy (" + hierarchy().source() + ")");
  return k;
}

void BindPrimitives(py::module_& m) {
  m.def("data_dir", &hierarchy::DataDir, "Folder of the shipped data (robots, hierarchy, presets).");
  m.def("robots", &hierarchy::BuiltinRobots, "Names of the shipped robots.");
  m.def("load_robot", [](const std::string& name) {
    auto r = Take(hierarchy::LoadEmbodiment(name));
    py::dict d;
    d["name"] = r.name;
    d["beta_L"] = r.beta_L;
    d["beta_B"] = r.beta_B;
    d["beta_A"] = r.beta_A;
    d["beta_F"] = r.beta_F;
    d["beta_sh"] = r.beta_sh;
    return d;
  }, py::arg("name"), "A shipped robot or robot file: its body-scaled parameters (m).");
  BindPrimitiveScene(m);
  BindCloud(m);
  BindPerception(m);
}

}  // namespace afford::python

PYBIND11_MODULE(afford, m) {
  namespace py = pybind11;
  m.doc() = "afford: whole-body affordances for humanoid robots (docs/PYTHON.md)";
  m.attr("__version__") = AFFORD_VERSION;
  // afford's one-line messages; a RuntimeError, so `except RuntimeError` catches it too.
  py::register_exception<afford::python::AffordError>(m, "Error", PyExc_RuntimeError);
  afford::python::BindPrimitives(m);
  afford::python::BindScenes(m);
  afford::python::BindMemory(m);
}

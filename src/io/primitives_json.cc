#include "afford/io/primitives_json.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "afford/core/file.h"

namespace afford::io {

using nlohmann::json;
using geometry::Vec3;

Result<std::string> ReadTextFile(const std::string& path) { return ReadFile(path); }

Status WriteTextFile(const std::string& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Fail(path, ": cannot write (", std::strerror(errno), ")");
  out.write(text.data(), std::streamsize(text.size()));
  out.close();
  if (!out) return Fail(path, ": write error");
  return {};
}

namespace {

struct Ctx {
  std::string src;
  std::string at;  // e.g. "primitives[2]"
  Error Err(const std::string& field, const std::string& what) const {
    return Fail(src, ": ", at, at.empty() ? "" : ".", field, ": ", what);
  }
};

Result<double> Number(const json& o, const char* key, const Ctx& c, bool required = true,
                      double def = 0) {
  if (!o.contains(key)) {
    if (required) return c.Err(key, "missing (expected a number)");
    return def;
  }
  const json& v = o.at(key);
  if (!v.is_number()) return c.Err(key, std::string("expected a number, got ") + v.type_name());
  const double d = v.get<double>();
  if (!std::isfinite(d)) return c.Err(key, "expected a finite number");
  return d;
}

Result<Vec3> Vector(const json& v, const std::string& field, const Ctx& c) {
  if (!v.is_array() || v.size() != 3) return c.Err(field, "expected [x, y, z]");
  Vec3 r;
  for (int k = 0; k < 3; ++k) {
    if (!v[k].is_number()) return c.Err(field, "expected [x, y, z] of numbers");
    r[k] = v[k].get<double>();
    if (!std::isfinite(r[k])) return c.Err(field, "expected finite coordinates (NaN or Inf given)");
  }
  return r;
}

Result<Vec3> VectorField(const json& o, const char* key, const Ctx& c) {
  if (!o.contains(key)) return c.Err(key, "missing (expected [x, y, z])");
  return Vector(o.at(key), key, c);
}

Result<geometry::Primitive> ParseOne(const json& o, const Ctx& c, const Vec3& up) {
  if (!o.is_object()) return Fail(c.src, ": ", c.at, ": expected an object");
  if (!o.contains("id") || !o["id"].is_number_integer())
    return c.Err("id", "missing or not an integer");
  const long long id = o["id"].get<long long>();
  if (id < 0 || id > 2147483647) return c.Err("id", "expected a non-negative 32-bit integer");
  if (!o.contains("type") || !o["type"].is_string()) return c.Err("type", "missing (plane, cylinder or sphere)");
  auto type = geometry::PrimitiveTypeFromString(o["type"].get<std::string>());
  if (!type) return c.Err("type", type.message());
  geometry::Shape shape;
  switch (*type) {
    case geometry::PrimitiveType::kPlane: {
      geometry::Plane pl;
      auto n = VectorField(o, "normal", c);
      if (!n) return n.error();
      pl.normal = *n;
      if (!o.contains("polygon") || !o["polygon"].is_array())
        return c.Err("polygon", "missing (expected [[x,y,z], ...])");
      const json& poly = o["polygon"];
      for (std::size_t i = 0; i < poly.size(); ++i) {
        auto v = Vector(poly[i], "polygon[" + std::to_string(i) + "]", c);
        if (!v) return v.error();
        pl.polygon.push_back(*v);
      }
      auto t = Number(o, "thickness", c, false, 0.01);
      if (!t) return t.error();
      pl.thickness = *t;
      if (o.contains("two_sided")) {
        if (!o["two_sided"].is_boolean()) return c.Err("two_sided", "expected true or false");
        pl.two_sided = o["two_sided"].get<bool>();
      }
      shape = std::move(pl);
      break;
    }
    case geometry::PrimitiveType::kCylinder: {
      geometry::Cylinder cy;
      auto p = VectorField(o, "point", c);
      if (!p) return p.error();
      auto a = VectorField(o, "axis", c);
      if (!a) return a.error();
      auto r = Number(o, "radius", c);
      if (!r) return r.error();
      auto l = Number(o, "length", c);
      if (!l) return l.error();
      cy.point = *p;
      cy.axis = *a;
      cy.radius = *r;
      cy.length = *l;
      shape = cy;
      break;
    }
    case geometry::PrimitiveType::kSphere: {
      geometry::Sphere sp;
      auto ce = VectorField(o, "center", c);
      if (!ce) return ce.error();
      auto r = Number(o, "radius", c);
      if (!r) return r.error();
      sp.center = *ce;
      sp.radius = *r;
      shape = sp;
      break;
    }
  }
  auto prim = geometry::MakePrimitive(int(id), std::move(shape), up);
  if (!prim) return Fail(c.src, ": ", c.at, ".", prim.message());
  if (o.contains("inliers") && o["inliers"].is_number_unsigned())
    prim->fit.inlier_count = o["inliers"].get<std::size_t>();
  if (o.contains("residual_rms") && o["residual_rms"].is_number())
    prim->fit.residual_rms = o["residual_rms"].get<double>();
  if (o.contains("segment") && o["segment"].is_number_integer())
    prim->fit.segment_id = o["segment"].get<int>();
  if (o.contains("open_axes")) {
    // Directions of box axes whose extent is a lower bound (Primitive::open_extent).
    const json& a = o["open_axes"];
    if (!a.is_array()) return c.Err("open_axes", "expected a list of [x, y, z] directions");
    for (std::size_t i = 0; i < a.size(); ++i) {
      const std::string field = "open_axes[" + std::to_string(i) + "]";
      auto v = Vector(a[i], field, c);
      if (!v) return v.error();
      if (v->norm() < 1e-9) return c.Err(field, "expected a non-zero direction");
      int best = -1;
      for (int k = 0; k < 3; ++k)
        if (std::abs(prim->box.axes.col(k).dot(v->normalized())) > std::cos(10.0 * M_PI / 180)) best = k;
      if (best < 0) return c.Err(field, "expected a direction within 10 degrees of one of the primitive's box axes");
      prim->open_extent[best] = true;
    }
  }
  return prim;
}

}  // namespace

namespace {
Result<PrimitiveScene> ParseImpl(std::string_view text, std::string_view source_name) {
  Ctx c{std::string(source_name), ""};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is the position of the error; report line and column.
    std::size_t line = 1, col = 1;
    for (std::size_t i = 0; i + 1 < e.byte && i < text.size(); ++i) {
      if (text[i] == '\n') { ++line; col = 1; } else { ++col; }
    }
    return Fail(c.src, ":", line, ":", col, ": invalid JSON (expected a primitives file)");
  } catch (const json::exception& e) {  // e.g. a number that overflows a double
    return Fail(c.src, ": invalid JSON (", e.what(), ")");
  }
  if (!j.is_object()) return Fail(c.src, ": expected a JSON object with \"schema\" and \"primitives\"");
  if (!j.contains("schema") || !j["schema"].is_string())
    return Fail(c.src, ": missing \"schema\" (expected \"afford.primitives/1\")");
  const std::string schema = j["schema"];
  if (schema.rfind("afford.primitives/", 0) != 0)
    return Fail(c.src, ": schema '", schema, "' is not a primitives file (expected afford.primitives/1)");
  if (schema != "afford.primitives/1")
    return Fail(c.src, ": unsupported schema version '", schema, "' (this build reads afford.primitives/1)");
  PrimitiveScene scene;
  if (j.contains("up")) {
    auto up = Vector(j["up"], "up", c);
    if (!up) return up.error();
    if (!(up->norm() > 1e-9)) return Fail(c.src, ": up: expected a non-zero direction");
    scene.up = up->normalized();
  }
  if (!j.contains("primitives") || !j["primitives"].is_array())
    return Fail(c.src, ": missing \"primitives\" (expected an array)");
  std::set<int> ids;
  const json& arr = j["primitives"];
  for (std::size_t i = 0; i < arr.size(); ++i) {
    Ctx ci{c.src, "primitives[" + std::to_string(i) + "]"};
    auto p = ParseOne(arr[i], ci, scene.up);
    if (!p) return p.error();
    if (!ids.insert(p->id).second) return ci.Err("id", "duplicate id " + std::to_string(p->id));
    scene.names.push_back(arr[i].value("name", std::string()));
    scene.primitives.push_back(std::move(*p));
  }
  return scene;
}

}  // namespace

Result<PrimitiveScene> ParsePrimitives(std::string_view text, std::string_view source_name) {
  // Field accessors can still throw on unexpected JSON types: one line, never a crash.
  try {
    return ParseImpl(text, source_name);
  } catch (const json::exception& e) {
    return Fail(std::string(source_name), ": unexpected JSON value (", e.what(), ")");
  }
}

Result<PrimitiveScene> ReadPrimitivesFile(const std::string& path) {
  auto text = ReadTextFile(path);
  if (!text) return text.error();
  if (text->find_first_not_of(" \t\r\n") == std::string::npos) return Fail(path, ": empty file");
  return ParsePrimitives(*text, path);
}

namespace {
json Vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
}  // namespace

std::string WritePrimitives(const PrimitiveScene& scene) {
  json j;
  j["schema"] = "afford.primitives/1";
  j["up"] = Vec(scene.up);
  json arr = json::array();
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const auto& p = scene.primitives[i];
    json o;
    o["id"] = p.id;
    o["type"] = std::string(geometry::ToString(p.type()));
    if (i < scene.names.size() && !scene.names[i].empty()) o["name"] = scene.names[i];
    if (const auto* pl = p.plane()) {
      o["normal"] = Vec(pl->normal);
      o["offset"] = pl->offset;
      json poly = json::array();
      for (const auto& v : pl->polygon) poly.push_back(Vec(v));
      o["polygon"] = poly;
      o["thickness"] = pl->thickness;
      if (pl->two_sided) o["two_sided"] = true;
    } else if (const auto* c = p.cylinder()) {
      o["point"] = Vec(c->point);
      o["axis"] = Vec(c->axis);
      o["radius"] = c->radius;
      o["length"] = c->length;
    } else {
      const auto* s = p.sphere();
      o["center"] = Vec(s->center);
      o["radius"] = s->radius;
    }
    if (p.fit.inlier_count) {
      o["inliers"] = p.fit.inlier_count;
      o["residual_rms"] = p.fit.residual_rms;
    }
    if (p.fit.segment_id >= 0) o["segment"] = p.fit.segment_id;
    json open = json::array();
    for (int k = 0; k < 3; ++k)
      if (p.open_extent[k]) open.push_back(Vec(Vec3(p.box.axes.col(k))));
    if (!open.empty()) o["open_axes"] = open;
    arr.push_back(o);
  }
  j["primitives"] = arr;
  return j.dump(1) + "\n";
}

Status WritePrimitivesFile(const PrimitiveScene& scene, const std::string& path) {
  return WriteTextFile(path, WritePrimitives(scene));
}

}  // namespace afford::io

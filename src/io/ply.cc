#include "afford/io/ply.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

namespace afford::io {

Status WritePly(const std::string& path, std::span<const ColouredPoint> points) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Fail(path, ": cannot write (", std::strerror(errno), ")");
  out << "ply\nformat binary_little_endian 1.0\ncomment written by afford\nelement vertex "
      << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\n"
         "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  for (const auto& p : points) {
    char rec[15];
    std::memcpy(rec, &p.x, 4);
    std::memcpy(rec + 4, &p.y, 4);
    std::memcpy(rec + 8, &p.z, 4);
    rec[12] = char(p.r);
    rec[13] = char(p.g);
    rec[14] = char(p.b);
    out.write(rec, 15);
  }
  out.close();
  if (!out) return Fail(path, ": write error");
  return {};
}

namespace {
float HueToRgb(float p, float q, float t) {
  if (t < 0) t += 1;
  if (t > 1) t -= 1;
  if (t < 1.f / 6) return p + (q - p) * 6 * t;
  if (t < 0.5f) return q;
  if (t < 2.f / 3) return p + (q - p) * (2.f / 3 - t) * 6;
  return p;
}
}  // namespace

void BeliefColour(belief::Mass m, std::uint8_t* r, std::uint8_t* g, std::uint8_t* b) {
  const float v = std::clamp(belief::DecisionValue(m), 0.f, 1.f);
  const float u = std::clamp(m.u(), 0.f, 1.f);
  const float hue = v / 3.f;  // 0 = red, 1/3 = green
  const float sat = 0.9f, light = 0.35f + 0.5f * u;
  const float q = light < 0.5f ? light * (1 + sat) : light + sat - light * sat;
  const float p = 2 * light - q;
  *r = std::uint8_t(std::lround(255 * HueToRgb(p, q, hue + 1.f / 3)));
  *g = std::uint8_t(std::lround(255 * HueToRgb(p, q, hue)));
  *b = std::uint8_t(std::lround(255 * HueToRgb(p, q, hue - 1.f / 3)));
}

void AppendFieldPoints(const sampling::Sampling& s, belief::ConstFieldRef field,
                       std::vector<ColouredPoint>* out) {
  const std::size_t R = std::size_t(s.rotations);
  for (std::size_t c = 0; c < s.contacts(); ++c) {
    std::size_t best = c * R;
    float be = -1;
    for (std::size_t k = 0; k < R; ++k) {
      const std::size_t i = c * R + k;
      const float e = 0.5f * (1 + field.b[i] - field.d[i]);
      if (e > be) { be = e; best = i; }
    }
    ColouredPoint pt;
    pt.x = s.cx[c] - 0.005f * s.zx[c];
    pt.y = s.cy[c] - 0.005f * s.zy[c];
    pt.z = s.cz[c] - 0.005f * s.zz[c];
    BeliefColour({field.b[best], field.d[best]}, &pt.r, &pt.g, &pt.b);
    out->push_back(pt);
  }
}

}  // namespace afford::io

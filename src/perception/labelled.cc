// S2 from given labels (labelled.h).
#include "afford/perception/labelled.h"

#include <algorithm>
#include <chrono>
#include <map>

namespace afford::perception {

Result<Segmentation> SegmentFromLabels(const Frame& frame, std::span<const std::int32_t> labels) {
  if (labels.size() != frame.of_input.size())
    return Fail("labels: expected ", frame.of_input.size(), " (one per input point), got ", labels.size());
  std::vector<std::int32_t> label(frame.size(), 0);
  std::vector<char> set(frame.size(), 0);
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const int k = frame.of_input[i];
    if (k < 0 || set[k]) continue;
    set[k] = 1;
    label[k] = labels[i];
  }
  std::map<std::int32_t, int> id;
  for (std::int32_t l : label)
    if (l != 0) id.emplace(l, 0);
  int next = 0;
  for (auto& [l, v] : id) v = next++;
  Segmentation seg;
  seg.segments = next;
  seg.segment.assign(frame.size(), -1);
  for (std::size_t k = 0; k < frame.size(); ++k)
    if (label[k] != 0) seg.segment[k] = id[label[k]];
  return seg;
}

Result<Perception> PerceiveFromLabels(const Cloud& cloud, const PipelineOptions& in) {
  if (!cloud.has_labels()) return Fail(cloud.source.empty() ? "cloud" : cloud.source, ": no point labels");
  if (Status s = in.Validate(); !s) return s.error();
  PipelineOptions o = in;
  if (o.threads > 0) o.preprocess.threads = o.primitives.threads = o.threads;
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const auto t0 = Clock::now();
  auto frame = Preprocess(cloud, o.preprocess);
  if (!frame) return frame.error();
  const auto t1 = Clock::now();
  auto seg = SegmentFromLabels(*frame, cloud.labels);
  if (!seg) return seg.error();
  const auto t2 = Clock::now();
  Perception out;
  out.up = o.up ? o.up->normalized() : Eigen::Vector3d::UnitZ();
  auto prims = ExtractPrimitives(*frame, *seg, o.primitives, out.up);
  if (!prims) return prims.error();
  const auto t3 = Clock::now();
  out.segment_of_point.assign(cloud.size(), -1);
  out.primitive_of_point.assign(cloud.size(), -1);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const int k = frame->of_input[i];
    if (k < 0) continue;
    out.segment_of_point[i] = seg->segment[k];
    out.primitive_of_point[i] = prims->label[k];
  }
  out.primitives = std::move(prims->primitives);
  out.segments = seg->segments;
  out.processed_points = frame->size();
  out.times.preprocess_ms = ms(t0, t1);
  out.times.segment_ms = ms(t1, t2);
  out.times.primitives_ms = ms(t2, t3);
  return out;
}

}  // namespace afford::perception

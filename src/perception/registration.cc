// registration.cc — S1: merge posed clouds, optional ICP, voxel de-duplication.
#include "afford/perception/registration.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/features/normal_3d_omp.h>
#include <pcl/registration/icp.h>
#include <pcl/search/kdtree.h>

#include <cmath>
#include <unordered_set>

namespace afford::perception {

Result<Cloud> Register(std::vector<Cloud> clouds, const RegistrationOptions& o,
                       std::vector<RigidPose>* refined) {
  if (Status s = o.Validate(); !s) return s.error();
  if (clouds.empty()) return Fail("registration: no clouds");
  if (refined) {
    refined->clear();
    for (const auto& c : clouds) refined->push_back(c.X_WS);
  }
  if (clouds.size() == 1) return std::move(clouds[0]);
  // Point-to-plane ICP (PCL IterativeClosestPointWithNormals): indoor scans
  // are mostly planes, on which point-to-point ICP slides and stalls.
  using PointN = pcl::PointNormal;
  auto to_pcl = [](const Cloud& c) {
    pcl::PointCloud<PointN>::Ptr pc(new pcl::PointCloud<PointN>);
    for (std::size_t i = 0; i < c.size(); ++i)
      if (c.valid(i)) {
        PointN q;
        q.x = c.points[i].x();
        q.y = c.points[i].y();
        q.z = c.points[i].z();
        pc->push_back(q);
      }
    return pc;
  };
  auto with_normals = [&](pcl::PointCloud<PointN>::Ptr pc) {
    pcl::NormalEstimationOMP<PointN, PointN> ne;
    ne.setInputCloud(pc);
    ne.setSearchMethod(pcl::search::KdTree<PointN>::Ptr(new pcl::search::KdTree<PointN>));
    ne.setKSearch(16);
    ne.compute(*pc);  // fills normal_x/y/z and curvature in place
    pcl::PointCloud<PointN>::Ptr out(new pcl::PointCloud<PointN>);
    for (const auto& q : *pc)
      if (std::isfinite(q.normal_x)) out->push_back(q);
    return out;
  };
  Cloud out;
  out.source = clouds[0].source + " (+" + std::to_string(clouds.size() - 1) + " registered)";
  out.X_WS = clouds[0].X_WS;
  const bool rgb = std::all_of(clouds.begin(), clouds.end(), [](const Cloud& c) { return c.has_rgb(); });
  const bool labels = std::all_of(clouds.begin(), clouds.end(), [](const Cloud& c) { return c.has_labels(); });
  pcl::PointCloud<PointN>::Ptr scene = to_pcl(clouds[0]);
  if (o.icp) scene = with_normals(scene);
  for (std::size_t k = 1; k < clouds.size(); ++k) {
    Cloud& c = clouds[k];
    if (o.icp) {
      pcl::IterativeClosestPointWithNormals<PointN, PointN> icp;
      icp.setInputSource(with_normals(to_pcl(c)));
      icp.setInputTarget(scene);
      icp.setMaxCorrespondenceDistance(o.icp_max_distance);
      icp.setMaximumIterations(o.icp_iterations);
      icp.setTransformationEpsilon(1e-10);
      pcl::PointCloud<PointN> aligned;
      icp.align(aligned);
      if (icp.hasConverged()) {
        const Eigen::Matrix4f M = icp.getFinalTransformation();
        RigidPose T;
        T.R = M.topLeftCorner<3, 3>().cast<double>();
        T.t = M.topRightCorner<3, 1>().cast<double>();
        for (auto& p : c.points)
          if (p.allFinite()) p = (T * p.cast<double>()).cast<float>();
        c.X_WS = T * c.X_WS;
        if (refined) (*refined)[k] = c.X_WS;
      }
      *scene += *with_normals(to_pcl(c));
    }
  }
  // Merge with voxel de-duplication (first point per voxel wins).
  std::unordered_set<std::uint64_t> seen;
  const double inv = o.dedup_leaf > 0 ? 1.0 / o.dedup_leaf : 0;
  for (const Cloud& c : clouds) {
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (!c.valid(i)) continue;
      const auto& p = c.points[i];
      if (inv > 0) {
        const auto q = [&](float v) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(v * inv)) & 0x1FFFFF); };
        const std::uint64_t key = (q(p.x()) << 42) | (q(p.y()) << 21) | q(p.z());
        if (!seen.insert(key).second) continue;
      }
      out.points.push_back(p);
      if (rgb) out.rgb.push_back(c.rgb[i]);
      if (labels) out.labels.push_back(c.labels[i]);
    }
  }
  out.width = static_cast<int>(out.points.size());
  out.height = 1;
  return out;
}

}  // namespace afford::perception

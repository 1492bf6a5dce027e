// segmentation.cc — S2 dispatch and the PCL-based methods (LCCP, region
// growing, Euclidean clustering).
#include "afford/perception/segmentation.h"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/lccp_segmentation.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/supervoxel_clustering.h>

#include <cmath>
#include <cstdlib>
#include <map>

#include "graph.h"
#include "organized.h"

namespace afford::perception {

namespace {

template <class PointT>
typename pcl::PointCloud<PointT>::Ptr ToPcl(const Frame& f) {
  typename pcl::PointCloud<PointT>::Ptr pc(new pcl::PointCloud<PointT>);
  pc->resize(f.points.size());
  for (std::size_t i = 0; i < f.points.size(); ++i) (*pc)[i].getVector3fMap() = f.points[i];
  return pc;
}

pcl::PointCloud<pcl::Normal>::Ptr NormalsToPcl(const Frame& f) {
  pcl::PointCloud<pcl::Normal>::Ptr pc(new pcl::PointCloud<pcl::Normal>);
  pc->resize(f.normals.size());
  for (std::size_t i = 0; i < f.normals.size(); ++i) {
    Eigen::Vector3f n = f.normals[i];
    if (!n.allFinite()) n = Eigen::Vector3f::UnitZ();  // PCL algorithms choke on NaN normals
    (*pc)[i].getNormalVector3fMap() = n;
    (*pc)[i].curvature = 0;
  }
  return pc;
}

// Renumbers labels (≥ 0 kept) densely in order of first appearance.
int Densify(std::vector<int>* labels) {
  std::map<int, int> m;
  for (int& l : *labels) {
    if (l < 0) continue;
    auto [it, ins] = m.try_emplace(l, static_cast<int>(m.size()));
    l = it->second;
  }
  return static_cast<int>(m.size());
}

// PCL cluster lists -> per-point segment ids (dense, −1: in no cluster).
Segmentation FromClusters(const std::vector<pcl::PointIndices>& clusters, std::size_t points) {
  Segmentation seg;
  seg.segment.assign(points, -1);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (int i : clusters[c].indices) seg.segment[i] = static_cast<int>(c);
  seg.segments = Densify(&seg.segment);
  return seg;
}

Segmentation Lccp(const Frame& f, const SegmentationOptions& o) {
  using PointT = pcl::PointXYZRGBA;
  auto pc = ToPcl<PointT>(f);
  for (auto& p : *pc) p.rgba = 0xFF808080u;
  pcl::SupervoxelClustering<PointT> super(static_cast<float>(o.voxel_resolution),
                                          static_cast<float>(o.seed_resolution));
  // The single-camera transform maps (x, y, z) to (x/z, y/z, log z): valid only
  // for points in a camera frame looking along +z. A cloud in world
  // coordinates (VIEWPOINT rotation, --pose) breaks PCL's octree bounds
  // assertion with it, so it is used only when every point has z > 0 and the
  // sensor sits at the origin.
  bool camera_frame = f.sensor_origin.isZero(1e-6f);
  for (const auto& p : *pc)
    if (!(p.z > 0.f)) {
      camera_frame = false;
      break;
    }
  super.setUseSingleCameraTransform(camera_frame);
  super.setInputCloud(pc);
  super.setNormalCloud(NormalsToPcl(f));
  super.setColorImportance(static_cast<float>(o.color_importance));
  super.setSpatialImportance(static_cast<float>(o.spatial_importance));
  super.setNormalImportance(static_cast<float>(o.normal_importance));
  std::map<std::uint32_t, pcl::Supervoxel<PointT>::Ptr> clusters;
  super.extract(clusters);
  std::multimap<std::uint32_t, std::uint32_t> adjacency;
  super.getSupervoxelAdjacency(adjacency);
  pcl::PointCloud<pcl::PointXYZL>::Ptr labeled = super.getLabeledCloud();
  pcl::LCCPSegmentation<PointT> lccp;
  lccp.setConcavityToleranceThreshold(static_cast<float>(o.concavity_tolerance_deg));
  lccp.setSanityCheck(o.sanity_criterion);
  lccp.setSmoothnessCheck(true, static_cast<float>(o.voxel_resolution),
                          static_cast<float>(o.seed_resolution), 0.1f);
  lccp.setKFactor(0);
  lccp.setMinSegmentSize(static_cast<std::uint32_t>(o.min_segment_size));
  lccp.setInputSupervoxels(clusters, adjacency);
  lccp.segment();
  lccp.relabelCloud(*labeled);
  Segmentation seg;
  seg.segment.assign(f.points.size(), -1);
  for (std::size_t i = 0; i < f.points.size() && i < labeled->size(); ++i) {
    const std::uint32_t l = (*labeled)[i].label;
    seg.segment[i] = l == 0 ? -1 : static_cast<int>(l);
  }
  seg.segments = Densify(&seg.segment);
  return seg;
}

Segmentation Region(const Frame& f, const SegmentationOptions& o) {
  auto pc = ToPcl<pcl::PointXYZ>(f);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  pcl::RegionGrowing<pcl::PointXYZ, pcl::Normal> rg;
  rg.setMinClusterSize(o.min_segment_size);
  rg.setSearchMethod(tree);
  rg.setNumberOfNeighbours(o.region_neighbors);
  rg.setInputCloud(pc);
  rg.setInputNormals(NormalsToPcl(f));
  rg.setSmoothnessThreshold(static_cast<float>(o.smoothness));
  rg.setCurvatureTestFlag(false);
  rg.setResidualTestFlag(false);
  std::vector<pcl::PointIndices> clusters;
  rg.extract(clusters);
  return FromClusters(clusters, f.points.size());
}

Segmentation Euclidean(const Frame& f, const SegmentationOptions& o) {
  auto pc = ToPcl<pcl::PointXYZ>(f);
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
  tree->setInputCloud(pc);
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(o.cluster_tolerance);
  ec.setMinClusterSize(o.min_segment_size);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(pc);
  std::vector<pcl::PointIndices> clusters;
  ec.extract(clusters);
  return FromClusters(clusters, f.points.size());
}

}  // namespace

Result<Segmentation> Segment(const Frame& frame, const SegmentationOptions& o) {
  if (Status s = o.Validate(); !s) return s.error();
  switch (o.method) {
    case SegmentationMethod::kOrganized:
      if (!frame.on_grid())
        return Fail("segmentation 'organized' needs an organized cloud without voxel grid "
                    "(use lccp, region or euclidean)");
      return internal::OrganizedSegment(frame, o);
    case SegmentationMethod::kGraph:
      return internal::GraphSegment(frame, o);
    case SegmentationMethod::kLccp:
      return Lccp(frame, o);
    case SegmentationMethod::kRegion: return Region(frame, o);
    case SegmentationMethod::kEuclidean: return Euclidean(frame, o);
    case SegmentationMethod::kNone: {
      Segmentation seg;
      seg.segment.assign(frame.points.size(), 0);
      seg.segments = 1;
      return seg;
    }
  }
  return Fail("segmentation: unknown method");
}

}  // namespace afford::perception

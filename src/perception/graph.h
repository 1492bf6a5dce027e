// graph.h — internal: the k-NN graph of unorganized frames and the "graph"
// segmentation on it. Source-only header.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <numeric>
#include <vector>

#include "afford/perception/preprocess.h"
#include "afford/perception/segmentation.h"

namespace afford::perception::internal {

// Disjoint sets with path halving; the smaller index becomes the root, so the
// result does not depend on the order of the joins.
struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(std::max(n, 0)) { std::iota(parent.begin(), parent.end(), 0); }
  int Find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Join(int a, int b) {
    a = Find(a); b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The k nearest other points of every point (nanoflann's exact k-d tree,
// DECISIONS 39), nearest first: (M·k) processed indices, −1 where fewer than
// k exist.
std::vector<int> KnnGraph(const std::vector<Eigen::Vector3f>& points, int k, int threads);
// The same from PCL's KdTreeFLANN, one nearestKSearch per point (the PCL
// reference, KnnSearch::kPcl).
std::vector<int> KnnGraphPcl(const std::vector<Eigen::Vector3f>& points, int k, int threads);

// The same on a grid frame, searched in the image instead of a k-d tree: the
// k nearest (3-D) of the points in a square window of grid cells around each
// point, the smallest window holding at least 3k others. On a depth image a
// point's nearest surface neighbours are its image neighbours; across a depth
// step the window still holds more than k points of the near surface.
std::vector<int> GridKnnGraph(const Frame& frame, int k, int threads);

// The "graph" segmentation (see segmentation.h). Uses Frame::neighbors when
// present, else builds a 16-NN graph.
Segmentation GraphSegment(const Frame& frame, const SegmentationOptions& o);

}  // namespace afford::perception::internal

// afford/strategy/perceive.h — perceiving a simulated world into the memory
// (SPEC §11, §12; docs/STRATEGIES.md "Perception"): the first step of every
// autonomous strategy and of each "perceive again".
//
// From the robot's current base (World::RobotBase(); the head views move
// with it): capture the head views (noise on, seeded), register them, perceive
// (perception::RegisteredSceneOptions: 2 cm voxel, region segmentation, up
// +z), add the scene (robot, primitives) to the memory, and add the
// free-space observation of every primitive with refuted poses (as `afford
// detect --free-space`: the hand volume of hypothesised prismatic grasps
// checked against the observed points). Everything the strategy later knows
// about the world comes from this belief, never from the world's state.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "afford/core/result.h"
#include "afford/fusion/free_space.h"
#include "afford/geometry/primitive.h"
#include "afford/memory/memory.h"
#include "afford/perception/cloud.h"
#include "afford/perception/pipeline.h"
#include "afford/sim/world.h"

namespace afford::strategy {

struct PerceiveOptions {
  std::uint64_t seed = 1;      // camera noise (each view gets seed + its index)
  bool noise = true;
  int threads = 0;             // capture and perception (0 = all cores)
  std::string name;            // scene name in the memory
  bool free_space = true;      // add the free-space observations
  // One head view, perceived as the organized frame it is (finer than the
  // registered 2 cm grid: bar handles survive); "" = every head view,
  // registered (perception::RegisteredSceneOptions).
  std::string view;
  // A cloud file (PCD/PLY, perception::LoadCloud; its viewpoint is its pose
  // in W) perceived instead of the head views (organized: as a frame, else as
  // a registered cloud); "" = the world's head views.
  std::string file;
  // Points outside this box (W) are dropped before perception (organized
  // clouds keep their grid: NaN); empty = no crop.
  Eigen::AlignedBox3d crop;
  fusion::FreeSpaceOptions free_space_options;
  Status Validate() const;
};

struct PerceivedScene {
  std::int64_t scene_id = 0;
  std::vector<geometry::Primitive> primitives;  // ids 1..n, W
  perception::Cloud cloud;                      // the registered cloud (W)
  sim::RigidPose base;                          // base the views were taken from
  std::size_t views = 0, free_space_blocked = 0;
  double perception_ms = 0;  // capture, registration, segmentation, primitives
  double capture_ms = 0;     // of which: the head views captured and registered (or the file read)
  perception::StageTimes stages;  // of which: preprocess (filter), segmentation, primitives
  std::vector<int> segment_of_point;    // per point of `cloud`: its segment, or −1
  std::vector<int> primitive_of_point;  // per point of `cloud`: index into `primitives`, or −1
  double detection_ms = 0;   // scene into the memory, visual G-Prismatic, free space (a run adds
                             // the OAC session's evaluation of the whole hierarchy)
};

// Errors: invalid options, the world has no head views, perception fails,
// the robot does not load, the memory rejects the scene.
Result<PerceivedScene> PerceiveIntoMemory(const sim::World& world, const std::string& robot,
                                          memory::Memory* memory, const PerceiveOptions& options = {});

}  // namespace afford::strategy

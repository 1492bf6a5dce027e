// afford sim capture — simulated depth frames of a world (SPEC §11): one PCD
// per view in the optical frame with its pose in VIEWPOINT and a `label`
// field, labels.json and views.json beside them (docs/SIM.md).
#include <cstdio>
#include <string>

#include "afford/hierarchy/embodiment.h"
#include "afford/sim/camera.h"
#include "cli.h"
#include "commands.h"

namespace afford::cmd {

int SimCapture(int argc, char** argv) {
  std::string world_arg, view, camera, noise = "on", out_dir;
  long seed = 1, threads = 1;
  bool images = false;
  cli::Parser p("afford sim capture",
                "Captures simulated Kinect-like depth frames (640x480, fx = fy = 525, range 0.5-4 m,\n"
                "noise sigma_z = 1.425e-3 z^2 and 1/8 px disparity quantisation) of an MJCF world by\n"
                "ray casting. Without --view or --camera it captures every head view (cameras named\n"
                "head*). Writes OUT/<view>.pcd (x y z rgb label, optical frame, pose in VIEWPOINT),\n"
                "OUT/labels.json (label -> body/geom names), OUT/views.json (poses, camera model)\n"
                "and with --images a shaded OUT/<view>.png. OUT is a dataset for afford eval\n"
                "segmentation as it is.");
  p.Option("--world", "W", "MJCF file or bundled world (kitchen, valve, clear-path, walkman, door)", &world_arg,
           true);
  p.Option("--view", "NAME", "one camera of the world by name", &view);
  p.Option("--camera", "POSE", "optical-frame pose x,y,z,qw,qx,qy,qz in the world instead of a view", &camera);
  p.Option("--noise", "on|off", "sensor noise and quantisation (default on); off gives exact depth", &noise);
  p.Integer("--seed", "N", "noise seed (default 1; view k uses N + k)", &seed);
  p.Integer("--threads", "N", "rows in parallel, 0 = all cores (default 1; frames are identical)", &threads);
  p.Flag("--images", "also write a shaded colour picture per view", &images);
  p.Option("--out", "DIR", "output folder (created)", &out_dir, true);
  if (int rc = p.Parse(argc, argv)) return cli::Done(rc);
  if (noise != "on" && noise != "off") return cli::Fail("sim capture: --noise: expected on or off, got '" + noise + "'");
  if (!view.empty() && !camera.empty()) return cli::Fail("sim capture: give --view or --camera, not both");
  if (seed < 0 || threads < 0) return cli::Fail("sim capture: --seed and --threads must be >= 0");

  sim::CaptureRequest request;
  request.view = view;
  request.camera_options.noise = noise == "on";
  request.camera_options.seed = static_cast<std::uint64_t>(seed);
  request.camera_options.threads = static_cast<int>(threads);
  if (!camera.empty()) {
    auto pose = perception::ParsePose(camera);
    if (!pose) return cli::Fail("sim capture: --camera: " + pose.message());
    request.camera = *pose;
  }
  auto path = sim::ResolveWorldPath(world_arg, hierarchy::DataDir());
  if (!path) return cli::Fail(path.message());
  auto world = sim::World::Load(*path);
  if (!world) return cli::Fail(world.message());
  auto views = sim::CaptureViews(*world, request);
  if (!views) return cli::Fail(views.message());
  if (auto s = sim::WriteCapture(*world, *views, out_dir, images, request.camera_options); !s)
    return cli::Fail(s.message());
  for (const auto& v : *views)
    std::printf("%s/%s.pcd: %zu of %zu pixels returned\n", out_dir.c_str(), v.name.c_str(), v.cloud.finite(),
                v.cloud.size());
  return 0;
}

}  // namespace afford::cmd

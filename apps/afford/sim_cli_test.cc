// `afford sim capture` on the command line: a capture is a dataset that
// `afford eval segmentation` scores as it is, and bad input is one line
// with a non-zero exit.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_test_util.h"

namespace afford {
namespace {

using testing_cli::Afford;
using testing_cli::CmdResult;

std::string Temp(const std::string& name) { return testing_cli::Tmp(name); }

void ExpectOneLineError(const CmdResult& r, const std::string& part) {
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
}

TEST(SimCliTest, CaptureIsADatasetForEvalSegmentation) {
  const std::string dir = Temp("sim_cli_capture"), eval = Temp("sim_cli_eval");
  std::filesystem::remove_all(dir);
  auto r = Afford("sim capture --world clear-path --view head_center --seed 2 --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/head_center.pcd"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/labels.json"));
  auto views = nlohmann::json::parse(std::ifstream(dir + "/views.json"));
  EXPECT_EQ(views["views"][0]["name"], "head_center");
  EXPECT_EQ(views["camera"]["fx"], 525);
  r = Afford("eval segmentation --dataset " + dir + " --out " + eval);
  ASSERT_EQ(r.code, 0) << r.err;
  auto summary = nlohmann::json::parse(std::ifstream(eval + "/summary.json"));
  EXPECT_NE(summary.dump().find("\"files\":1"), std::string::npos) << summary.dump();
}

TEST(SimCliTest, BadInputIsOneLine) {
  const std::string out = Temp("sim_cli_bad");
  ExpectOneLineError(Afford("sim capture --world kitchen --view head_nope --out " + out),
                     "no camera 'head_nope' (head views: head_center");
  ExpectOneLineError(Afford("sim capture --world nowhere --out " + out), "unknown world 'nowhere'");
  const std::string bad = Temp("sim_cli_bad.xml"), nobase = Temp("sim_cli_nobase.xml");
  std::ofstream(bad) << "<mujoco><worldbody><geom type='nonsense'/></worldbody></mujoco>";
  std::ofstream(nobase) << "<mujoco><worldbody><geom type='plane' size='1 1 1'/></worldbody></mujoco>";
  ExpectOneLineError(Afford("sim capture --world " + bad + " --out " + out), "MuJoCo: ");
  ExpectOneLineError(Afford("sim capture --world " + nobase + " --out " + out), "no site 'robot_base'");
  // Inside the fixed box of clear-path (x 1.4–1.8, y −0.5–−0.1, z 0–0.6 m).
  ExpectOneLineError(Afford("sim capture --world clear-path --camera 1.6,-0.45,0.2,1,0,0,0 --out " + out),
                     "is inside geom 'fixed_box_shell' of body 'fixed_box'");
  ExpectOneLineError(Afford("sim capture --world clear-path --noise maybe --out " + out), "--noise");
}

}  // namespace
}  // namespace afford

// The pilot service driven directly with afford.pilot/1 messages on the
// walkman world (fixed seed): the bundled pilot script sent as `command`
// messages ends in the state `afford run walkman --pilot` reaches; bad and
// out-of-order messages get error replies; an emergency stop ends a running
// execution with outcome "stopped"; the payload messages decode.
#include "afford/pilot/service.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <mutex>
#include <thread>

#include "afford/core/data_dir.h"
#include "afford/io/primitives_json.h"
#include "afford/pilot/server.h"
#include "afford/strategy/strategy.h"
#include "client.h"

namespace afford::pilot {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("afford_service_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  return d.string();
}

// Every message the service sent, thread-safe.
struct Inbox {
  std::mutex mu;
  std::vector<Json> all;
  std::function<void()> on_progress;  // called (unlocked) as a progress message arrives
  Send send = [this](int, const Json& m) {
    {
      std::lock_guard<std::mutex> l(mu);
      all.push_back(m);
    }
    if (on_progress && m.value("type", "") == "progress") on_progress();
  };
  std::vector<Json> Of(const std::string& type) {
    std::lock_guard<std::mutex> l(mu);
    std::vector<Json> out;
    for (const auto& m : all)
      if (m.value("type", "") == type) out.push_back(m);
    return out;
  }
};

std::unique_ptr<Service> OpenService(const std::string& name) {
  ServiceOptions o;
  o.out = TempDir(name);
  o.seed = 1;
  auto s = Service::Open(o);
  EXPECT_TRUE(s.ok()) << s.message();
  return s ? std::move(*s) : nullptr;
}

// The reply to one message (the last message to the client).
Json Send1(Service& s, Inbox& in, const Json& m) {
  s.Handle(7, m, in.send);
  std::lock_guard<std::mutex> l(in.mu);
  return in.all.back();
}

Json Command(const Json& c, int id = 1) { return {{"type", "command"}, {"id", id}, {"command", c}}; }

// `afford run walkman --pilot data/pilot/walkman.json` (seed 1), once per test program.
struct ScriptRun {
  std::string script = DataDir() + "/pilot/walkman.json";
  strategy::RunOptions options;
  Result<strategy::Report> report = Fail("not run");
  static const ScriptRun& Get() {
    static const ScriptRun r = [] {
      ScriptRun x;
      x.options.scenario = "walkman";
      x.options.pilot = x.script;
      x.options.seed = 1;
      x.options.out = TempDir("run");
      x.report = strategy::Run(x.options);
      return x;
    }();
    return r;
  }
  Json Commands() const {
    auto text = io::ReadTextFile(script);
    return text ? Json::parse(*text)["commands"] : Json::array();
  }
};

// The service ended where the script run ended: the same steps and outcomes,
// the same world, the same memory (actions and observations, scene by scene).
void ExpectSameState(const ScriptRun& sr, Service& s) {
  const strategy::Report* run = &*sr.report;
  const strategy::Report& got = s.session().report();
  ASSERT_EQ(got.steps.size(), run->steps.size());
  for (std::size_t k = 0; k < got.steps.size(); ++k) {
    EXPECT_EQ(got.steps[k].oac, run->steps[k].oac);
    EXPECT_EQ(got.steps[k].primitive, run->steps[k].primitive);
    EXPECT_EQ(got.steps[k].outcome, run->steps[k].outcome);
    EXPECT_DOUBLE_EQ(got.steps[k].measured, run->steps[k].measured);
  }
  strategy::Report world;
  strategy::MeasureWorld(s.session().world(), &world);
  ASSERT_EQ(world.bodies.size(), run->bodies.size());
  for (const auto& [name, change] : run->bodies) {
    EXPECT_NEAR(world.bodies.at(name).moved, change.moved, 1e-9) << name;
    EXPECT_NEAR(world.bodies.at(name).rotated, change.rotated, 1e-9) << name;
  }
  // The memory: the same actions and observations, scene by scene.
  auto mem = memory::Memory::Open(sr.options.out + "/memory.db");
  ASSERT_TRUE(mem.ok()) << mem.message();
  auto a = mem->Scenes();
  auto b = s.session().memory().Scenes();
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->size(), b->size());
  for (std::size_t k = 0; k < a->size(); ++k) {
    auto aa = mem->Actions((*a)[k].id), ba = s.session().memory().Actions((*b)[k].id);
    auto ao = mem->Observations((*a)[k].id), bo = s.session().memory().Observations((*b)[k].id);
    ASSERT_TRUE(aa.ok() && ba.ok() && ao.ok() && bo.ok());
    ASSERT_EQ(aa->size(), ba->size());
    for (std::size_t j = 0; j < aa->size(); ++j) EXPECT_EQ((*aa)[j].outcome, (*ba)[j].outcome);
    ASSERT_EQ(ao->size(), bo->size());
    for (std::size_t j = 0; j < ao->size(); ++j) {
      EXPECT_EQ((*ao)[j].affordance, (*bo)[j].affordance);
      EXPECT_EQ((*ao)[j].primitive_id, (*bo)[j].primitive_id);
      EXPECT_FLOAT_EQ((*ao)[j].outcome.b, (*bo)[j].outcome.b);
    }
  }
}

TEST(ServiceTest, ScriptAsMessagesEndsLikeTheScriptRun) {
  const ScriptRun& sr = ScriptRun::Get();
  ASSERT_TRUE(sr.report.ok()) << sr.report.message();
  const strategy::Report* run = &*sr.report;
  ASSERT_FALSE(run->steps.empty()) << run->summary;
  auto s = OpenService("service");
  ASSERT_TRUE(s);
  Inbox in;
  const Json cmds = sr.Commands();
  ASSERT_FALSE(cmds.empty());
  for (std::size_t i = 0; i < cmds.size(); ++i) {
    const Json r = Send1(*s, in, Command(cmds[i], static_cast<int>(i)));
    ASSERT_EQ(r["type"], "ack") << r.dump();
    EXPECT_EQ(r["id"], i);
  }
  ExpectSameState(sr, *s);
  // What the pilot saw: an outcome, scenes, selections, proposals, progress.
  ASSERT_FALSE(in.Of("outcome").empty());
  EXPECT_EQ(in.Of("outcome").front()["outcome"], run->steps.front().outcome);
  EXPECT_FALSE(in.Of("progress").empty());
  EXPECT_FALSE(in.Of("proposals").empty());
  EXPECT_GE(in.Of("scene").size(), 2u);
}

// The same script as a pilot's `command` messages over the WebSocket (the
// server's transport, control and worker in between) ends in the same state.
TEST(ServiceTest, ScriptOverTheWebSocketEndsLikeTheScriptRun) {
  const ScriptRun& sr = ScriptRun::Get();
  ASSERT_TRUE(sr.report.ok()) << sr.report.message();
  auto s = OpenService("websocket");
  ASSERT_TRUE(s);
  ServerOptions so;
  so.port = 0;
  Server server(so);
  ASSERT_TRUE(server.Start(s.get()).ok());
  internal::Client pilot;
  ASSERT_TRUE(pilot.Connect("127.0.0.1", server.port()).ok());
  ASSERT_TRUE(pilot.Send({{"type", "hello"}, {"role", "pilot"}}).ok());
  auto welcome = pilot.ReceiveType("welcome");
  ASSERT_TRUE(welcome.ok()) << welcome.message();
  EXPECT_EQ((*welcome)["role"], "pilot");
  const Json cmds = sr.Commands();
  for (std::size_t i = 0; i < cmds.size(); ++i) {
    ASSERT_TRUE(pilot.Send(Command(cmds[i], static_cast<int>(i))).ok());
    Json r = Json::object();  // this command's ack or error; the broadcasts in between are skipped
    while (!((r.value("type", "") == "ack" || r.value("type", "") == "error") && r.value("id", -1) == int(i))) {
      auto m = pilot.Receive(300);
      ASSERT_TRUE(m.ok()) << "command " << i << ": " << m.message();
      r = *m;
    }
    ASSERT_EQ(r["type"], "ack") << r.dump();
  }
  pilot.Close();
  server.Stop();
  ExpectSameState(sr, *s);
}

TEST(ServiceTest, BadMessagesGetErrorRepliesAndChangeNothing) {
  auto s = OpenService("bad");
  ASSERT_TRUE(s);
  Inbox in;
  const std::vector<std::pair<Json, std::string>> cases = {
      {Json::array({1, 2}), "type: expected an object"},
      {{{"type", 3}}, "type: expected an object"},
      {{{"type", "grab"}}, "type: 'grab' is not a message"},
      {{{"type", "command"}}, "command.command: expected"},
      {Command({{"command", "shift"}, {"delta", {0, 1}}}), "command.delta: expected [x, y, z]"},
      {Command({{"command", "select"}, {"primitive", "3"}}), "command.primitive: expected an integer"},
      {Command({{"command", "pose"}, {"position", {1, 2, 3}}, {"rotation", {2, 0, 0, 0}}}), "command.rotation"},
      {Command({{"command", "execute"}}), "command: choose an OAC first"},
      {Command({{"command", "oac"}, {"name", "remove"}}), "command: select a primitive first"},
      {{{"type", "evaluate"}, {"pose", {{"position", {1, 2, 3}}}}}, "evaluate: choose an OAC first"},
      {{{"type", "field"}, {"primitive", 1}, {"affordance", "Hodl"}}, "field.affordance: 'Hodl'"},
      {{{"type", "field"}, {"primitive", 999}, {"affordance", "Lift"}}, "field.primitive: 999"},
      {{{"type", "cloud"}, {"stage", "raw"}}, "cloud.stage: expected"},
      {{{"type", "pipeline"}, {"source", "disk"}}, "pipeline.source"},
      {{{"type", "pipeline"}, {"view", "nowhere"}}, "pipeline.view: 'nowhere'"},
      {{{"type", "pipeline"}, {"crop", {{"min", {0, 0}}, {"max", {1, 1, 1}}}}}, "pipeline.crop.min: expected [x, y, z]"},
      {{{"type", "pipeline"}, {"crop", {{"min", {0, 0, 2}}, {"max", {1, 1, 1}}}}}, "pipeline.crop: expected max > min"},
      {{{"type", "pipeline"}, {"source", "file"}}, "pipeline.file: expected a cloud file"},
      {{{"type", "pipeline"}, {"source", "file"}, {"file", "/nonexistent.pcd"}}, "pipeline: "},
      {{{"type", "undo"}}, "undo: nothing to undo"},
  };
  for (const auto& [m, expect] : cases) {
    Json r;
    ASSERT_NO_THROW(r = Send1(*s, in, m)) << m.dump();
    ASSERT_EQ(r["type"], "error") << m.dump() << " → " << r.dump();
    const std::string msg = r["message"].get<std::string>();
    EXPECT_NE(msg.find(expect), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EXPECT_TRUE(s->session().report().steps.empty());
  EXPECT_EQ(s->session().selected(), 0);
}

// The pipeline: a crop box keeps the primitives inside it; a cloud file is
// perceived instead of the head views.
TEST(ServiceTest, PipelineCropsAndReadsCloudFiles) {
  auto s = OpenService("pipeline");
  ASSERT_TRUE(s);
  Inbox in;
  const std::size_t all = s->session().scene().primitives.size();
  const Json crop = {{"min", {1.5, -0.6, 0.05}}, {"max", {2.1, 0.4, 1.2}}};  // the board T4 and its stand
  const Json r = Send1(*s, in, {{"type", "pipeline"}, {"source", "camera"}, {"crop", crop}, {"continuous", false}});
  ASSERT_EQ(r["type"], "ack") << r.dump();
  const auto& prims = s->session().scene().primitives;
  EXPECT_GT(prims.size(), 0u);
  EXPECT_LT(prims.size(), all);
  for (const auto& p : prims) EXPECT_LT((p.box.center - Eigen::Vector3d(1.8, -0.1, 0.6)).norm(), 0.9) << p.id;
  ASSERT_FALSE(in.Of("scene").empty());
  EXPECT_EQ(in.Of("scene").back()["primitives"].size(), prims.size());
  const Json f = Send1(*s, in, {{"type", "pipeline"}, {"source", "file"},
                                {"file", DataDir() + "/clouds/table_scene_mug_stereo_textured.pcd"}});
  ASSERT_EQ(f["type"], "ack") << f.dump();
  EXPECT_GT(s->session().scene().primitives.size(), 0u);
  EXPECT_EQ(s->session().scene().scene_id, 3);
}

TEST(ServiceTest, PayloadsAfterAChoice) {
  auto s = OpenService("payloads");
  ASSERT_TRUE(s);
  Inbox in;
  ASSERT_EQ(Send1(*s, in, Command({{"command", "select"}, {"point", {1.2, 1.03, 0.45}}}))["type"], "ack");
  ASSERT_EQ(Send1(*s, in, Command({{"command", "oac"}, {"name", "remove"}}))["type"], "ack");
  const Json sel = s->SelectionMessage();
  ASSERT_EQ(sel["poses"].size(), 1u);
  // The gizmo: the belief at the proposed pose, then at a pose 30 cm off.
  Json pose = sel["poses"][0];
  const Json at = Send1(*s, in, {{"type", "evaluate"}, {"hand", 0}, {"pose", pose}});
  ASSERT_EQ(at["type"], "belief") << at.dump();
  EXPECT_EQ(at["sample"], s->session().proposal()->poses[0]);
  EXPECT_LT(at["distance"].get<double>(), 0.05);
  EXPECT_NEAR(at["e"].get<double>(), s->session().proposal()->e, 1e-6);
  // Shift and undo.
  ASSERT_EQ(Send1(*s, in, Command({{"command", "shift"}, {"delta", {0, 0, 0.3}}}))["type"], "ack");
  EXPECT_EQ(s->SelectionMessage()["undo"], 1);
  ASSERT_EQ(Send1(*s, in, {{"type", "undo"}})["type"], "ack");
  EXPECT_EQ(s->SelectionMessage()["poses"], sel["poses"]);
  // Why: a chain from the OAC's affordance down to property leaves.
  const Json ex = Send1(*s, in, {{"type", "explain"}});
  ASSERT_EQ(ex["type"], "explanation") << ex.dump();
  ASSERT_GE(ex["chain"].size(), 3u);
  EXPECT_EQ(ex["chain"][0]["depth"], 0);
  bool leaf = false;
  for (const auto& c : ex["chain"]) leaf |= !c["threshold"].is_null() && !c["measured"].is_null();
  EXPECT_TRUE(leaf) << ex.dump();
  // The field: one position (3 × uint16) and one value per contact.
  const Json f = Send1(*s, in, {{"type", "field"}, {"primitive", s->session().selected()}, {"affordance", "Lift"}});
  ASSERT_EQ(f["type"], "field") << f.dump();
  const std::size_t n = f["contacts"].get<std::size_t>();
  ASSERT_GT(n, 0u);
  EXPECT_EQ(f["positions"].get<std::string>().size(), (6 * n + 2) / 3 * 4);
  EXPECT_EQ(f["values"].get<std::string>().size(), (n + 2) / 3 * 4);
  const Json c = Send1(*s, in, {{"type", "cloud"}, {"stage", "labelled"}});
  ASSERT_EQ(c["type"], "cloud");
  EXPECT_GT(c["count"].get<std::size_t>(), 1000u);
  // Segments (S2) and primitives (S3) label the same points differently; the
  // captured cloud has no labels.
  const Json seg = Send1(*s, in, {{"type", "cloud"}, {"stage", "segmented"}});
  const Json cap = Send1(*s, in, {{"type", "cloud"}, {"stage", "captured"}});
  ASSERT_TRUE(c.contains("labels") && seg.contains("labels"));
  EXPECT_EQ(seg["count"], c["count"]);
  EXPECT_NE(seg["labels"], c["labels"]);
  EXPECT_FALSE(cap.contains("labels"));
  EXPECT_EQ(cap["count"], c["count"]);
  const Json im = Send1(*s, in, {{"type", "image"}});
  ASSERT_EQ(im["type"], "image") << im.dump().substr(0, 200);
  EXPECT_EQ(im["png"].get<std::string>().rfind("iVBORw0KGgo", 0), 0u);  // the PNG signature
  const Json scene = s->SceneMessage();
  ASSERT_FALSE(scene["primitives"].empty());
  EXPECT_FALSE(scene["primitives"][0]["affordances"].empty());
  std::printf("message sizes (bytes): scene %zu, field %zu (%zu contacts), cloud %zu (%zu points), image %zu\n",
              scene.dump().size(), f.dump().size(), n, c.dump().size(), c["count"].get<std::size_t>(),
              im.dump().size());
}

// Both kinds of OAC: a validation (Lift on the pipe T1) and an execution
// (remove on T1's support).
TEST(ServiceTest, StopEndsARunningOac) {
  for (const auto& [oac, point] : std::vector<std::pair<std::string, Json>>{
           {"validate-lift", {1.2, 0.7, 0.93}}, {"remove", {1.2, 1.03, 0.45}}}) {
    auto s = OpenService("stop_" + oac);
    ASSERT_TRUE(s);
    Inbox in;
    ASSERT_EQ(Send1(*s, in, Command({{"command", "select"}, {"point", point}}))["type"], "ack");
    ASSERT_EQ(Send1(*s, in, Command({{"command", "oac"}, {"name", oac}}))["type"], "ack") << oac;
    // The stop comes from the main thread as soon as the first phase has
    // begun; the worker holds that phase until it has come (a blocked
    // approach ends in a few steps).
    std::atomic<bool> begun{false}, stopped{false};
    in.on_progress = [&] {
      begun = true;
      while (!stopped) std::this_thread::yield();
    };
    Json reply;
    std::thread worker([&] { reply = Send1(*s, in, Command({{"command", "execute"}}, 9)); });
    while (!begun) std::this_thread::yield();
    s->Stop();
    stopped = true;
    worker.join();
    ASSERT_FALSE(in.Of("progress").empty()) << oac;
    EXPECT_EQ(reply["type"], "ack") << reply.dump();
    const auto out = in.Of("outcome");
    ASSERT_EQ(out.size(), 1u) << oac;
    EXPECT_EQ(out[0]["outcome"], "stopped") << out[0].dump();
    ASSERT_EQ(s->session().report().steps.size(), 1u);
    EXPECT_EQ(s->session().report().steps[0].observation, 0) << "no evidence from a stopped OAC";
    EXPECT_FALSE(s->session().running());
  }
}

}  // namespace
}  // namespace afford::pilot

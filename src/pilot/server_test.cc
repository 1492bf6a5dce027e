// The pilot server's transport (server.h) against a fake handler, through a
// real HTTP/WebSocket client on loopback (pilot/client.h), any free port.
#include "afford/pilot/server.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <thread>

#include "afford/pilot/load.h"
#include "pilot/beast.h"
#include "pilot/client.h"
#include "pilot/http.h"

namespace afford::pilot {
namespace {

namespace fs = std::filesystem;
using internal::Client;
using internal::HttpGet;

// `command` with {"command": "execute"} runs until Stop() or 5 s, with a
// `progress` broadcast at the start and an `outcome` broadcast at the end;
// `image` broadcasts an `image` of 400 KB with the message's id as `seq`;
// every other message gets an `ack`.
class FakeHandler : public Handler {
 public:
  Json Welcome() override { return {{"world", "fake"}, {"robot", "walkman"}, {"oacs", Json::array()}}; }
  std::vector<Json> Snapshot() override { return {{{"type", "state"}, {"running", nullptr}}}; }
  void Handle(int client, const Json& m, const Send& send) override {
    const Json id = m.value("id", Json());
    const Json cmd = m.value("command", Json::object());
    if (m["type"] == "command" && cmd.is_object() && cmd.value("command", "") == "execute") return Execute(send);
    if (m["type"] == "image") return send(kBroadcast, {{"type", "image"}, {"seq", id}, {"png", std::string(400000, 'x')}});
    send(client, {{"type", "ack"}, {"id", id}});
  }
  void Stop() override { stop_ = true; }

 private:
  void Execute(const Send& send) {
    stop_ = false;
    send(kBroadcast, {{"type", "progress"}, {"oac", "fake"}, {"phase", "running"}});
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (!stop_ && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    send(kBroadcast, {{"type", "outcome"}, {"oac", "fake"}, {"outcome", stop_ ? "stopped" : "success"}});
  }
  std::atomic<bool> stop_{false};
};

class PilotServer : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) / ("pilot_web_" + std::to_string(::getpid()));
    fs::create_directories(root_ / "web");
    Write(root_ / "web" / "index.html", "<!doctype html><title>pilot</title>");
    Write(root_ / "web" / "app.js", "console.log('pilot');");
    Write(root_ / "web" / "app.css", "body{}");
    Write(root_ / "secret.txt", "SECRET");
  }
  void TearDown() override {
    if (server_) server_->Stop();
    fs::remove_all(root_);
  }
  static void Write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

  Status StartServer(ServerOptions o = {}) {
    o.port = 0;
    if (o.web_root.empty()) o.web_root = (root_ / "web").string();
    server_ = std::make_unique<Server>(o);
    return server_->Start(&handler_);
  }
  int port() const { return server_->port(); }

  // Connected, hello'd and welcomed; the welcome in *welcome.
  std::unique_ptr<Client> Join(const std::string& role, Json* welcome = nullptr, const std::string& host = "127.0.0.1",
                               const std::string& target = "/ws") {
    auto c = std::make_unique<Client>();
    auto st = c->Connect(host, port(), target);
    EXPECT_TRUE(st) << st.message();
    EXPECT_TRUE(c->Send({{"type", "hello"}, {"role", role}}));
    auto w = c->ReceiveType("welcome");
    EXPECT_TRUE(w) << w.message();
    if (welcome && w) *welcome = *w;
    return c;
  }

  // The next `error` message's text (skipping others), "" on failure.
  static std::string NextError(Client& c, Json* error = nullptr) {
    auto e = c.ReceiveType("error");
    if (!e) return "no error: " + e.message();
    if (error) *error = *e;
    return e->value("message", "");
  }

  fs::path root_;
  FakeHandler handler_;
  std::unique_ptr<Server> server_;
};

TEST(PilotProtocol, NeedsControlIsTheApplyingTypes) {
  for (const char* t : {"command", "pipeline", "undo"}) EXPECT_TRUE(NeedsControl(t)) << t;
  for (const char* t : {"evaluate", "explain", "field", "cloud", "image", "stop", "ping", "hello"})
    EXPECT_FALSE(NeedsControl(t)) << t;
}

TEST(PilotHttp, SafePathRefusesEverythingThatCouldLeaveTheRoot) {
  EXPECT_EQ(internal::SafePath("/"), "index.html");
  EXPECT_EQ(internal::SafePath("/app.js"), "app.js");
  EXPECT_EQ(internal::SafePath("/assets/a%20b.png"), "assets/a b.png");
  for (const char* bad : {"", "app.js", "/../x", "/a/../../x", "/%2e%2e/x", "/..%2fx", "//etc/passwd", "/a\\b",
                          "/a%00.js", "/a/./b", "/a//b", "/%zz", "/%2"})
    EXPECT_FALSE(internal::SafePath(bad)) << bad;
  EXPECT_EQ(internal::ContentType("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(internal::ContentType("x.bin"), "application/octet-stream");
}

TEST_F(PilotServer, ServesStaticFilesWithTheirContentTypes) {
  ASSERT_TRUE(StartServer());
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port()) + "/");
  EXPECT_TRUE(server_->token().empty());
  auto js = HttpGet("127.0.0.1", port(), "/app.js");
  ASSERT_TRUE(js) << js.message();
  EXPECT_EQ(js->status, 200);
  EXPECT_EQ(js->content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(js->body, "console.log('pilot');");
  auto index = HttpGet("127.0.0.1", port(), "/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_EQ(index->content_type, "text/html; charset=utf-8");
  EXPECT_NE(index->body.find("<title>pilot</title>"), std::string::npos);
  EXPECT_EQ(HttpGet("127.0.0.1", port(), "/app.css")->content_type, "text/css; charset=utf-8");
  EXPECT_EQ(HttpGet("127.0.0.1", port(), "/nothing.js")->status, 404);
}

// A browser that accepts gzip gets the precompressed sibling (the bytes of
// app.js.gz, Content-Encoding gzip, the type of app.js); others the plain file.
TEST_F(PilotServer, ServesPrecompressedFilesToBrowsersThatAcceptGzip) {
  Write(root_ / "web" / "app.js.gz", "GZIPPED");
  ASSERT_TRUE(StartServer());
  auto gz = HttpGet("127.0.0.1", port(), "/app.js", "", 10, "gzip, deflate, br");
  ASSERT_TRUE(gz) << gz.message();
  EXPECT_EQ(gz->body, "GZIPPED");
  EXPECT_EQ(gz->content_encoding, "gzip");
  EXPECT_EQ(gz->content_type, "text/javascript; charset=utf-8");
  auto plain = HttpGet("127.0.0.1", port(), "/app.js", "", 10, "identity");
  ASSERT_TRUE(plain);
  EXPECT_EQ(plain->body, "console.log('pilot');");
  EXPECT_TRUE(plain->content_encoding.empty());
  auto css = HttpGet("127.0.0.1", port(), "/app.css", "", 10, "gzip");  // no sibling: the file
  ASSERT_TRUE(css);
  EXPECT_EQ(css->body, "body{}");
  EXPECT_TRUE(css->content_encoding.empty());
}

TEST_F(PilotServer, AMissingBundleGivesAPageSayingHowToBuildIt) {
  ServerOptions o;
  o.web_root = (root_ / "not-built").string();
  ASSERT_TRUE(StartServer(o));
  auto page = HttpGet("127.0.0.1", port(), "/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("make pilot"), std::string::npos);
  EXPECT_EQ(HttpGet("127.0.0.1", port(), "/app.js")->status, 404);
}

TEST_F(PilotServer, RefusesPathTraversal) {
  ASSERT_TRUE(StartServer());
  for (const char* target : {"/../secret.txt", "/%2e%2e/secret.txt", "/..%2fsecret.txt", "/x/../../secret.txt",
                             "//etc/passwd", "/app.js%00.txt"}) {
    auto r = HttpGet("127.0.0.1", port(), target);
    ASSERT_TRUE(r) << target << ": " << r.message();
    EXPECT_EQ(r->status, 400) << target;
    EXPECT_EQ(r->body.find("SECRET"), std::string::npos) << target;
  }
}

TEST_F(PilotServer, WelcomesWithProtocolClientRoleAndTheHandlersSnapshot) {
  ASSERT_TRUE(StartServer());
  Client c;
  ASSERT_TRUE(c.Connect("127.0.0.1", port()));
  ASSERT_TRUE(c.Send({{"type", "ping"}, {"id", 1}}));
  Json e;
  EXPECT_EQ(NextError(c, &e), "send hello first");
  EXPECT_EQ(e["id"], 1);
  ASSERT_TRUE(c.Send({{"type", "hello"}, {"role", "commander"}}));
  EXPECT_NE(NextError(c).find("hello: role"), std::string::npos);
  ASSERT_TRUE(c.Send({{"type", "hello"}, {"role", "pilot"}}));
  auto w = c.Receive();
  ASSERT_TRUE(w) << w.message();
  EXPECT_EQ((*w)["type"], "welcome");
  EXPECT_EQ((*w)["protocol"], "afford.pilot/1");
  EXPECT_EQ((*w)["role"], "pilot");
  EXPECT_EQ((*w)["world"], "fake");
  ASSERT_TRUE((*w)["client"].is_number_integer());
  auto state = c.Receive();
  ASSERT_TRUE(state);
  EXPECT_EQ((*state)["type"], "state");
  EXPECT_EQ((*state)["control"], (*w)["client"]);  // the server stamps control
  ASSERT_TRUE(c.Send({{"type", "ping"}, {"id", 2}}));
  auto pong = c.ReceiveType("pong");
  ASSERT_TRUE(pong);
  EXPECT_EQ((*pong)["id"], 2);
  EXPECT_TRUE(c.ReceiveType("stats")) << "a stats message every second";
}

TEST_F(PilotServer, BadMessagesGetOneLineErrorsAndTheConnectionStays) {
  ASSERT_TRUE(StartServer());
  auto c = Join("pilot");
  ASSERT_TRUE(c->SendText("{not json"));
  EXPECT_EQ(NextError(*c).rfind("not JSON", 0), 0u);
  ASSERT_TRUE(c->SendText("[1, 2]"));
  EXPECT_EQ(NextError(*c), "expected a JSON object");
  Json e;
  ASSERT_TRUE(c->Send({{"id", 7}}));
  EXPECT_EQ(NextError(*c, &e), "expected a string 'type'");
  EXPECT_EQ(e["id"], 7);
  ASSERT_TRUE(c->Send({{"type", 5}, {"id", 8}}));
  EXPECT_EQ(NextError(*c, &e), "expected a string 'type'");
  EXPECT_EQ(e["id"], 8);
  ASSERT_TRUE(c->Send({{"type", "dance"}, {"id", 9}}));
  EXPECT_EQ(NextError(*c, &e), "unknown message type \"dance\"");
  EXPECT_EQ(e["id"], 9);
  ASSERT_TRUE(c->Send({{"type", "hello"}, {"role", "pilot"}}));
  EXPECT_EQ(NextError(*c), "hello: already said");
  ASSERT_TRUE(c->Send({{"type", "evaluate"}, {"id", 10}}));  // the handler's
  auto ack = c->ReceiveType("ack");
  ASSERT_TRUE(ack);
  EXPECT_EQ((*ack)["id"], 10);
}

// Mutations of valid messages (a fixed seed): each gets whatever reply it
// earns, and the connection still answers a ping afterwards.
TEST_F(PilotServer, MutatedMessagesNeverBreakTheConnection) {
  ServerOptions o;
  o.rate = 100000;
  ASSERT_TRUE(StartServer(o));
  auto c = Join("viewer");
  const std::vector<std::string> valid = {
      R"({"type":"ping","id":1})", R"({"type":"evaluate","hand":0,"pose":{"position":[0,0,1]}})",
      R"({"type":"command","id":2,"command":{"command":"select","primitive":3}})", R"({"type":"hello","role":"pilot"})"};
  std::mt19937 rng(7);
  const std::string alphabet = "{}[]\":,0123456789-.eE truefalsnul\\u";
  for (int i = 0; i < 300; ++i) {
    std::string m = valid[rng() % valid.size()];
    for (int k = 0, n = 1 + int(rng() % 4); k < n && !m.empty(); ++k) {
      const std::size_t at = rng() % m.size();
      const char ch = alphabet[rng() % alphabet.size()];
      switch (rng() % 3) {
        case 0: m[at] = ch; break;
        case 1: m.insert(m.begin() + long(at), ch); break;
        default: m.erase(at, 1);
      }
    }
    ASSERT_TRUE(c->SendText(m)) << m;
  }
  ASSERT_TRUE(c->Send({{"type", "ping"}, {"id", 1234}}));
  for (;;) {
    auto r = c->Receive();
    ASSERT_TRUE(r) << r.message();
    if (r->value("type", "") == "pong" && (*r)["id"] == 1234) break;
  }
}

TEST_F(PilotServer, AnOversizedMessageClosesWith1009) {
  ServerOptions o;
  o.max_message = 4096;
  ASSERT_TRUE(StartServer(o));
  auto c = Join("viewer");
  ASSERT_TRUE(c->Send({{"type", "ping"}, {"pad", std::string(3000, 'x')}}));
  EXPECT_TRUE(c->ReceiveType("pong")) << "below the limit";
  ASSERT_TRUE(c->Send({{"type", "ping"}, {"pad", std::string(5000, 'x')}}));
  for (;;) {
    auto r = c->Receive();
    if (r) continue;  // stats, …
    EXPECT_EQ(r.message(), "closed (code 1009)");
    break;
  }
  EXPECT_EQ(c->close_code(), 1009);
}

TEST_F(PilotServer, OverTheRateGetsErrorsButStopIsStillAccepted) {
  ServerOptions o;
  o.rate = 3;
  ASSERT_TRUE(StartServer(o));
  auto c = Join("pilot");
  // 20 messages: all within the limit only if they took more than 6 s.
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(c->Send({{"type", "ping"}, {"id", i}}));
  EXPECT_EQ(NextError(*c), "rate limit");
  ASSERT_TRUE(c->Send({{"type", "stop"}}));
  EXPECT_TRUE(c->ReceiveType("stopped"));
}

TEST_F(PilotServer, TokenIsRequiredOffTheDefaultAddress) {
  ServerOptions o;
  o.bind = "127.0.0.2";
  if (auto st = StartServer(o); !st) GTEST_SKIP() << "no 127.0.0.2 here: " << st.message();
  const std::string token = server_->token();
  ASSERT_EQ(token.size(), 32u);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(server_->url().find("?token=" + token), std::string::npos);
  const std::string host = "127.0.0.2";
  EXPECT_EQ(HttpGet(host, port(), "/")->status, 401);
  EXPECT_EQ(HttpGet(host, port(), "/app.js?token=0123")->status, 401);
  EXPECT_EQ(HttpGet(host, port(), "/", "wrong")->status, 401);
  EXPECT_EQ(HttpGet(host, port(), "/app.js?token=" + token)->status, 200);
  EXPECT_EQ(HttpGet(host, port(), "/app.js", token)->status, 200);
  Client none, wrong;
  EXPECT_EQ(none.Connect(host, port(), "/ws").message(), "HTTP 401");
  EXPECT_EQ(wrong.Connect(host, port(), "/ws?token=" + std::string(32, '0')).message(), "HTTP 401");
  Json w;
  auto query = Join("pilot", &w, host, "/ws?token=" + token);
  EXPECT_EQ(w["role"], "pilot");
  Client bearer;
  ASSERT_TRUE(bearer.Connect(host, port(), "/ws", token));
}

TEST_F(PilotServer, AnyBindButExactly127001GetsAToken) {
  ServerOptions o;
  o.bind = "0.0.0.0";
  ASSERT_TRUE(StartServer(o));
  ASSERT_EQ(server_->token().size(), 32u);
  EXPECT_EQ(HttpGet("127.0.0.1", port(), "/")->status, 401);
  server_->Stop();
  ServerOptions given;
  given.token = "s3cret";
  ASSERT_TRUE(StartServer(given));
  EXPECT_EQ(server_->token(), "s3cret");
  EXPECT_EQ(HttpGet("127.0.0.1", port(), "/")->status, 401);
  EXPECT_EQ(HttpGet("127.0.0.1", port(), "/?token=s3cret")->status, 200);
}

TEST_F(PilotServer, OnePilotAtATime) {
  ASSERT_TRUE(StartServer());
  Json wa, wb;
  auto a = Join("pilot", &wa);
  auto b = Join("pilot", &wb);
  EXPECT_EQ(wa["role"], "pilot");
  EXPECT_EQ(wb["role"], "viewer");
  EXPECT_EQ(wb["control"], wa["client"]);
  const std::string pilot = std::to_string(wa["client"].get<int>());
  ASSERT_TRUE(b->Send({{"type", "command"}, {"id", 3}, {"command", {{"command", "perceive"}}}}));
  Json e;
  EXPECT_EQ(NextError(*b, &e), "viewers cannot send 'command' (pilot in control: client " + pilot + ")");
  EXPECT_EQ(e["id"], 3);
  ASSERT_TRUE(b->Send({{"type", "evaluate"}, {"id", 4}}));  // needs no control
  EXPECT_TRUE(b->ReceiveType("ack"));
  ASSERT_TRUE(b->Send({{"type", "take_control"}}));
  EXPECT_EQ(NextError(*b), "take_control: client " + pilot + " is in control");
  a->Close();
  a.reset();
  auto freed = b->ReceiveType("control");
  ASSERT_TRUE(freed) << freed.message();
  EXPECT_TRUE((*freed)["pilot"].is_null());
  ASSERT_TRUE(b->Send({{"type", "take_control"}}));
  auto taken = b->ReceiveType("control");
  ASSERT_TRUE(taken);
  EXPECT_EQ((*taken)["pilot"], wb["client"]);
  ASSERT_TRUE(b->Send({{"type", "command"}, {"id", 5}, {"command", {{"command", "perceive"}}}}));
  auto ack = b->ReceiveType("ack");
  ASSERT_TRUE(ack);
  EXPECT_EQ((*ack)["id"], 5);
}

TEST_F(PilotServer, EmergencyStopFromAViewerStopsARunningExecute) {
  ASSERT_TRUE(StartServer());
  Json wv;
  auto pilot = Join("pilot");
  auto viewer = Join("viewer", &wv);
  ASSERT_TRUE(pilot->Send({{"type", "command"}, {"id", 1}, {"command", {{"command", "execute"}}}}));
  ASSERT_TRUE(viewer->ReceiveType("progress")) << "the execute is running";
  // Queued behind the running execute; the stop drops it.
  ASSERT_TRUE(pilot->Send({{"type", "command"}, {"id", 2}, {"command", {{"command", "execute"}}}}));
  ASSERT_TRUE(pilot->Send({{"type", "ping"}, {"id", 9}}));
  ASSERT_TRUE(pilot->ReceiveType("pong")) << "the server answers while the handler runs";
  ASSERT_TRUE(viewer->Send({{"type", "stop"}}));
  const std::string by = std::to_string(wv["client"].get<int>());
  for (Client* c : {pilot.get(), viewer.get()}) {
    // stopped, the outcome and (to the pilot) the dropped command's error, in
    // any order; well before the execute's own 5 s.
    std::map<std::string, Json> got;
    const std::size_t want = c == pilot.get() ? 3 : 2;
    while (got.size() < want) {
      auto m = c->Receive(3.0);
      ASSERT_TRUE(m) << m.message();
      const std::string type = m->value("type", "");
      if (type == "stopped" || type == "outcome" || type == "error") got[type] = *m;
    }
    EXPECT_EQ(got["stopped"]["by"], wv["client"]);
    EXPECT_EQ(got["outcome"]["outcome"], "stopped");
    if (c == pilot.get()) {
      EXPECT_EQ(got["error"]["message"], "'command' dropped: stop by client " + by);
      EXPECT_EQ(got["error"]["id"], 2);
    }
  }
}

TEST_F(PilotServer, AViewerThatDoesNotReadIsDroppedAndTheOthersGoOn) {
  ServerOptions o;
  o.max_pending = 1 << 20;
  o.rate = 100000;
  ASSERT_TRUE(StartServer(o));
  auto pilot = Join("pilot");
  auto fast = Join("viewer");
  auto slow = Join("viewer");  // never reads until the end
  // 100 broadcasts of 400 KB: 40 MB, more than the socket buffers and the
  // slow viewer's 1 MiB queue can hold.
  constexpr int kCount = 100;
  for (int k = 0; k < kCount; ++k) {
    ASSERT_TRUE(pilot->Send({{"type", "image"}, {"id", k}}));
    for (Client* c : {pilot.get(), fast.get()}) {
      auto m = c->ReceiveType("image");
      ASSERT_TRUE(m) << k << ": " << m.message();
      ASSERT_EQ((*m)["seq"], k);
    }
  }
  int got = 0;
  while (slow->ReceiveType("image")) ++got;
  EXPECT_LT(got, kCount) << "the slow viewer was cut off";
}

TEST_F(PilotServer, TheClientPastMaxClientsGets503) {
  ServerOptions o;
  o.max_clients = 2;
  ASSERT_TRUE(StartServer(o));
  auto a = Join("pilot");
  auto b = Join("viewer");
  Client c;
  EXPECT_EQ(c.Connect("127.0.0.1", port()).message(), "HTTP 503");
  b->Close();
  b.reset();
  // The slot is free once the server has seen b go; a few tries at most.
  Status st = Fail("not tried");
  for (int i = 0; i < 50 && !st; ++i) {
    Client d;
    st = d.Connect("127.0.0.1", port());
    if (!st) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(st) << st.message();
}

TEST_F(PilotServer, GarbageHttpIsDroppedAndTheServerGoesOn) {
  ASSERT_TRUE(StartServer());
  for (const std::string& junk : {std::string("GARBAGE\r\n\r\n"), "GET / HTTP/1.1\r\nX: " + std::string(40000, 'a'),
                                 std::string("\0\1\2\3", 4)}) {
    internal::net::io_context ioc;
    internal::tcp::socket s(ioc);
    s.connect({internal::net::ip::make_address("127.0.0.1"), static_cast<unsigned short>(port())});
    boost::system::error_code ec;
    internal::net::write(s, internal::net::buffer(junk), ec);
    s.shutdown(internal::tcp::socket::shutdown_send, ec);
    char buf[256];
    while (!ec) s.read_some(internal::net::buffer(buf), ec);  // until the server closes
  }
  auto r = HttpGet("127.0.0.1", port(), "/app.js");
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->status, 200);
}

TEST_F(PilotServer, StartFailsWithOneLineOnABadAddress) {
  ServerOptions o;
  o.bind = "localhost:80";
  auto st = StartServer(o);
  ASSERT_FALSE(st);
  EXPECT_EQ(st.message(), "pilot: bind: expected an IP address, got 'localhost:80'");
}

TEST(PilotLoad, TwentyViewersThreeSecondsWithoutErrors) {
  LoadOptions o;
  o.viewers = 20;
  o.seconds = 3;
  auto r = RunLoad(o);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(r->errors, 0) << (r->first_errors.empty() ? "" : r->first_errors.front());
  EXPECT_GT(r->sent, 0);
  EXPECT_EQ(r->received, r->expected);
  EXPECT_GT(r->bytes_out, 0u);
}

}  // namespace
}  // namespace afford::pilot

// The load test (load.h): a built-in handler that answers every command with
// an ack and a broadcast, one pilot and N viewers as threads of this process.
#include "afford/pilot/load.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "afford/pilot/server.h"
#include "pilot/client.h"

namespace afford::pilot {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

// Every command: `ack` to the sender, `log` with the command's id (as `seq`)
// and `payload` bytes of padding to everybody.
class BroadcastHandler : public Handler {
 public:
  explicit BroadcastHandler(int payload) : pad_(std::max(0, payload), 'x') {}
  Json Welcome() override { return {{"world", "load"}, {"robot", ""}, {"oacs", Json::array()}}; }
  std::vector<Json> Snapshot() override { return {{{"type", "state"}, {"running", nullptr}}}; }
  void Handle(int client, const Json& m, const Send& send) override {
    const Json id = m.value("id", Json());
    send(client, {{"type", "ack"}, {"id", id}});
    send(kBroadcast, {{"type", "log"}, {"seq", id}, {"line", pad_}});
  }
  void Stop() override {}

 private:
  std::string pad_;
};

struct Shared {
  explicit Shared(long n) : sent_ns(std::size_t(n)) {}
  std::vector<std::atomic<std::int64_t>> sent_ns;  // by command id
  std::atomic<long> final_sent{-1};                // set when the pilot is done
  std::atomic<int> ready{0}, failed{0};            // viewers welcomed / failed before
  std::mutex mu;
  long errors = 0;
  std::vector<std::string> first_errors;

  void Error(const std::string& line) {
    std::lock_guard lock(mu);
    ++errors;
    if (first_errors.size() < 5) first_errors.push_back(line);
  }
};

struct ViewerResult {
  std::vector<double> latency_ms;
  std::uint64_t bytes_out = 0;
};

Status Join(internal::Client& c, int port, const char* role) {
  if (auto st = c.Connect("127.0.0.1", port); !st) return st;
  if (auto st = c.Send({{"type", "hello"}, {"role", role}}); !st) return st;
  auto w = c.ReceiveType("welcome");
  if (!w) return w.error();
  if ((*w)["role"] != role) return Fail("welcomed as ", (*w)["role"].dump(), ", expected ", role);
  return {};
}

void Viewer(int port, Shared& sh, ViewerResult& out) {
  internal::Client c;
  if (auto st = Join(c, port, "viewer"); !st) {
    ++sh.failed;
    return sh.Error("viewer: " + st.message());
  }
  ++sh.ready;
  long got = 0;
  for (;;) {
    const long fin = sh.final_sent;
    if (fin >= 0 && got >= fin) break;
    auto r = c.Receive(3.0);
    if (!r) return sh.Error("viewer: " + r.message() + " after " + std::to_string(got) + " broadcasts");
    const std::string type = r->value("type", "");
    if (type == "log") {
      const long seq = (*r)["seq"].get<long>();
      out.latency_ms.push_back(double(NowNs() - sh.sent_ns[std::size_t(seq)]) / 1e6);
      ++got;
    } else if (type == "error") {
      sh.Error("viewer: error: " + r->value("message", ""));
    } else if (type == "stats") {
      out.bytes_out = (*r)["bytes_out"].get<std::uint64_t>();
    }
  }
  c.Close();
}

void Pilot(int port, int viewers, long n, double period_s, Shared& sh) {
  internal::Client c;
  if (auto st = Join(c, port, "pilot"); !st) return sh.Error("pilot: " + st.message()), sh.final_sent.store(0);
  const auto wait_end = Clock::now() + std::chrono::seconds(30);
  while (sh.ready + sh.failed < viewers && Clock::now() < wait_end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const auto t0 = Clock::now();
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
  long k = 0;
  for (; k < n; ++k) {
    std::this_thread::sleep_until(t0 + k * period);
    sh.sent_ns[std::size_t(k)] = NowNs();
    Json cmd = {{"type", "command"}, {"id", k}, {"command", {{"op", "shift"}, {"hand", 0}, {"dx", 0.01}}}};
    if (auto st = c.Send(cmd); !st) {
      sh.Error("pilot: " + st.message());
      break;
    }
    for (;;) {  // its own broadcast back, so that the pilot is drained too
      auto r = c.Receive(5.0);
      if (!r) return sh.Error("pilot: " + r.message()), sh.final_sent.store(k);
      if (r->value("type", "") == "error") sh.Error("pilot: error: " + r->value("message", ""));
      if (r->value("type", "") == "log" && (*r)["seq"] == k) break;
    }
  }
  sh.final_sent = k;
  c.Close();
}

double Percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0;
  const auto rank = static_cast<std::size_t>(std::ceil(p * double(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

}  // namespace

Result<LoadReport> RunLoad(const LoadOptions& o) {
  if (o.viewers < 1 || !(o.seconds > 0) || !(o.period_s > 0))
    return Fail("bench pilot: expected viewers >= 1, seconds > 0 and period > 0");
  BroadcastHandler handler(o.payload);
  ServerOptions so;
  so.port = 0;
  so.threads = o.server_threads;
  so.max_clients = std::max(so.max_clients, o.viewers + 1);
  Server server(so);
  if (auto st = server.Start(&handler); !st) return st.error();
  const long n = std::max(1L, std::lround(o.seconds / o.period_s));
  Shared sh(n);
  std::vector<ViewerResult> results(std::size_t(o.viewers));
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back(Viewer, server.port(), std::ref(sh), std::ref(r));
  const auto t0 = Clock::now();
  Pilot(server.port(), o.viewers, n, o.period_s, sh);
  for (auto& t : threads) t.join();
  server.Stop();
  LoadReport rep;
  rep.viewers = o.viewers;
  rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  rep.sent = sh.final_sent;
  rep.expected = rep.sent * o.viewers;
  std::vector<double> all;
  for (const auto& r : results) {
    all.insert(all.end(), r.latency_ms.begin(), r.latency_ms.end());
    rep.bytes_out = std::max(rep.bytes_out, r.bytes_out);
  }
  rep.received = long(all.size());
  std::sort(all.begin(), all.end());
  rep.p50_ms = Percentile(all, 0.50);
  rep.p99_ms = Percentile(all, 0.99);
  rep.max_ms = all.empty() ? 0 : all.back();
  rep.errors = sh.errors;
  rep.first_errors = sh.first_errors;
  return rep;
}

}  // namespace afford::pilot

// The pilot server: one io_context (ServerOptions::threads threads), a strand
// per connection, and one worker thread that calls Handler::Handle in
// arrival order (handler.h). The protocol part (hello, control, stop,
// validation) is Hub; the sockets are HttpSession and WsSession.
#include "afford/pilot/server.h"

#include <atomic>
#include <cmath>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <vector>

#include "pilot/beast.h"
#include "pilot/http.h"

namespace afford::pilot {

bool NeedsControl(std::string_view type) {
  return type == "command" || type == "pipeline" || type == "undo";
}

namespace {

using namespace internal;  // net, beast, http, websocket, tcp (pilot/beast.h)
using Clock = std::chrono::steady_clock;
using Text = std::shared_ptr<const std::string>;

// Client → server types that go to the handler (docs/PILOT.md).
const std::set<std::string, std::less<>> kHandlerTypes = {
    "command", "pipeline", "evaluate", "explain", "field", "cloud", "image", "undo"};

bool IsType(const Json& m, std::string_view type) {
  if (!m.is_object()) return false;
  const auto t = m.find("type");
  return t != m.end() && t->is_string() && t->get_ref<const std::string&>() == type;
}

std::string Encode(const Json& m) { return m.dump(-1, ' ', false, Json::error_handler_t::replace); }

Text Share(const Json& m) { return std::make_shared<const std::string>(Encode(m)); }

// A message type quoted for an error line: at most 40 characters, escaped.
std::string Quoted(const std::string& type) {
  return Encode(Json(type.size() > 40 ? type.substr(0, 40) + "…" : type));
}

// A message's integer `id`, or null.
Json IdOf(const Json& m) {
  const auto i = m.is_object() ? m.find("id") : m.end();
  return i != m.end() && i->is_number_integer() ? *i : Json();
}

Json ErrorMessage(const Json& id, std::string message) {
  Json m = {{"type", "error"}, {"message", std::move(message)}};
  if (!id.is_null()) m["id"] = id;
  return m;
}

Json ControlMessage(int pilot) {
  return {{"type", "control"}, {"pilot", pilot ? Json(pilot) : Json()}};
}

class WsSession;
using SessionPtr = std::shared_ptr<WsSession>;

// Work for the worker thread: a message for the handler, or a client's join
// (welcome and snapshot).
struct Task {
  int client = 0;
  Json message;
  bool join = false;
};

class Hub {
 public:
  explicit Hub(const ServerOptions& o) : o_(o) {}

  const ServerOptions& options() const { return o_; }
  const std::string& token() const { return token_; }
  const std::string& root() const { return root_; }
  Handler* handler() const { return handler_; }

  void Configure(Handler* handler, std::string token, std::string root);
  // An upgraded connection, registered unless max_clients are connected.
  SessionPtr Add(beast::tcp_stream&& stream);
  void Receive(const SessionPtr& s, const std::string& text);  // on s's strand
  void Disconnected(int client);                             // once per session
  void Deliver(int client, const Json& m);                   // Send; any thread
  void Stats(double seconds);
  void Work();                                   // the worker thread's loop
  void Quit();                                   // ends Work()
  std::vector<SessionPtr> Sessions();

 private:
  void Reply(WsSession& s, const Json& m);
  void Hello(WsSession& s, const Json& m, const Json& id);
  void TakeControl(WsSession& s, const Json& id);
  void ReleaseControl(WsSession& s, const Json& id);
  void EmergencyStop(WsSession& s);
  void Join(const SessionPtr& s);
  void Run(const Task& t);
  void BroadcastLocked(const Text& text);  // mu_ held
  void Enqueue(Task t);

  const ServerOptions& o_;
  Handler* handler_ = nullptr;
  std::string token_, root_;
  Send send_;
  std::atomic<int> next_id_{1};
  std::mutex mu_;  // clients_, control_, tasks_, quit_, each session's joined
  std::condition_variable cv_;
  std::map<int, SessionPtr> clients_;
  int control_ = 0;  // the pilot's client id; 0 = nobody
  std::deque<Task> tasks_;
  bool quit_ = false;
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Hub& hub, beast::tcp_stream&& stream, int id) : hub_(hub), ws_(std::move(stream)), id_(id) {}
  int id() const { return id_; }

  void Accept(Request request);
  void Queue(Text text);  // any thread
  void Close();           // any thread: close frame "going away"

  // Counts a message; false when over `rate` in the current second.
  bool Tick(int rate);

  bool hello = false;                      // strand only
  bool joined = false;                     // Hub::mu_
  std::atomic<std::uint64_t> bytes_out{0};
  std::uint64_t stats_bytes = 0;           // Hub::Stats only

 private:
  void Read();
  void OnRead(beast::error_code ec);
  void Write();
  void OnWrite(beast::error_code ec, std::size_t n);
  void Gone();  // strand: unregisters once

  Hub& hub_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer in_;
  std::deque<Text> out_;
  std::size_t pending_ = 0;
  bool gone_ = false;
  const int id_;
  Clock::time_point window_{};
  int count_ = 0;
};

// ---- WsSession -------------------------------------------------------------

void WsSession::Accept(Request request) {
  auto t = websocket::stream_base::timeout::suggested(beast::role_type::server);
  t.keep_alive_pings = true;  // idle browsers answer pings; dead ones time out
  ws_.set_option(t);
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& r) { r.set(http::field::server, "afford-pilot"); }));
  ws_.read_message_max(hub_.options().max_message);
  ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
    if (ec) return self->Gone();
    self->Read();
  });
}

void WsSession::Read() {
  ws_.async_read(in_, [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
}

void WsSession::OnRead(beast::error_code ec) {
  if (ec) return Gone();  // closed, 1009 (Beast sent the close frame), reset
  const std::string text = beast::buffers_to_string(in_.data());
  in_.consume(in_.size());
  if (ws_.got_text()) hub_.Receive(shared_from_this(), text);
  else Queue(Share(ErrorMessage(Json(), "expected a text message (one JSON object)")));
  if (!gone_) Read();
}

void WsSession::Queue(Text text) {
  net::post(ws_.get_executor(), [self = shared_from_this(), text = std::move(text)] {
    if (self->gone_) return;
    self->pending_ += text->size();
    if (self->pending_ > self->hub_.options().max_pending && !self->out_.empty()) {
      // A viewer that cannot keep up is dropped rather than buffered without bound.
      self->Gone();
      beast::get_lowest_layer(self->ws_).close();
      return;
    }
    self->out_.push_back(std::move(text));
    if (self->out_.size() == 1) self->Write();
  });
}

void WsSession::Write() {
  ws_.text(true);
  ws_.async_write(net::buffer(*out_.front()), [self = shared_from_this()](beast::error_code ec, std::size_t n) {
    self->OnWrite(ec, n);
  });
}

void WsSession::OnWrite(beast::error_code ec, std::size_t n) {
  if (ec) return Gone();
  bytes_out += n;
  pending_ -= out_.front()->size();
  out_.pop_front();
  if (!out_.empty() && !gone_) Write();
}

void WsSession::Close() {
  net::post(ws_.get_executor(), [self = shared_from_this()] {
    if (self->gone_) return;
    self->Gone();
    self->ws_.async_close(websocket::close_code::going_away, [self](beast::error_code) {});
  });
}

bool WsSession::Tick(int rate) {
  const auto now = Clock::now();
  if (now - window_ >= std::chrono::seconds(1)) window_ = now, count_ = 0;
  return ++count_ <= rate;
}

void WsSession::Gone() {
  if (gone_) return;
  gone_ = true;
  hub_.Disconnected(id_);
}

// ---- Hub: the protocol -----------------------------------------------------

void Hub::Configure(Handler* handler, std::string token, std::string root) {
  handler_ = handler;
  token_ = std::move(token);
  root_ = std::move(root);
  send_ = [this](int client, const Json& m) { Deliver(client, m); };
}

SessionPtr Hub::Add(beast::tcp_stream&& stream) {
  std::lock_guard lock(mu_);
  if (quit_ || int(clients_.size()) >= o_.max_clients) return nullptr;
  auto s = std::make_shared<WsSession>(*this, std::move(stream), next_id_++);
  clients_[s->id()] = s;
  return s;
}

void Hub::Reply(WsSession& s, const Json& m) { s.Queue(Share(m)); }

void Hub::Receive(const SessionPtr& s, const std::string& text) {
  const bool within_rate = s->Tick(o_.rate);
  Json m;
  try {
    m = Json::parse(text);
  } catch (const Json::parse_error& e) {
    return Reply(*s, ErrorMessage(Json(), "not JSON: syntax error at byte " + std::to_string(e.byte)));
  }
  if (!m.is_object()) return Reply(*s, ErrorMessage(Json(), "expected a JSON object"));
  const Json id = IdOf(m);
  const auto t = m.find("type");
  if (t == m.end() || !t->is_string()) return Reply(*s, ErrorMessage(id, "expected a string 'type'"));
  const std::string type = *t;
  if (type == "stop") return EmergencyStop(*s);  // any client, any time, over any limit
  if (!within_rate) return Reply(*s, ErrorMessage(id, "rate limit"));
  if (!s->hello && type != "hello") return Reply(*s, ErrorMessage(id, "send hello first"));
  if (type == "hello") return Hello(*s, m, id);
  if (type == "ping") return Reply(*s, {{"type", "pong"}, {"id", id}});
  if (type == "take_control") return TakeControl(*s, id);
  if (type == "release_control") return ReleaseControl(*s, id);
  if (!kHandlerTypes.contains(type)) return Reply(*s, ErrorMessage(id, "unknown message type " + Quoted(type)));
  if (NeedsControl(type)) {
    std::lock_guard lock(mu_);
    if (control_ != s->id()) {
      const std::string who = control_ ? "pilot in control: client " + std::to_string(control_)
                                       : "nobody in control: send take_control";
      s->Queue(Share(ErrorMessage(id, "viewers cannot send '" + type + "' (" + who + ")")));
      return;
    }
  }
  Enqueue({s->id(), std::move(m), false});
}

void Hub::Hello(WsSession& s, const Json& m, const Json& id) {
  const auto role = m.find("role");
  if (s.hello) return Reply(s, ErrorMessage(id, "hello: already said"));
  if (role == m.end() || !role->is_string() || (*role != "pilot" && *role != "viewer"))
    return Reply(s, ErrorMessage(id, "hello: role: expected \"pilot\" or \"viewer\""));
  const auto bw = m.find("bandwidth");
  if (bw != m.end() && (!bw->is_string() || (*bw != "low" && *bw != "full")))
    return Reply(s, ErrorMessage(id, "hello: bandwidth: expected \"low\" or \"full\""));
  s.hello = true;
  if (*role == "pilot") {
    std::lock_guard lock(mu_);
    if (control_ == 0) {
      control_ = s.id();
      BroadcastLocked(Share(ControlMessage(control_)));
    }
  }
  Enqueue({s.id(), Json(), true});
}

void Hub::TakeControl(WsSession& s, const Json& id) {
  std::lock_guard lock(mu_);
  if (control_ != 0 && control_ != s.id()) {
    s.Queue(Share(ErrorMessage(id, "take_control: client " + std::to_string(control_) + " is in control")));
    return;
  }
  control_ = s.id();
  BroadcastLocked(Share(ControlMessage(control_)));
}

void Hub::ReleaseControl(WsSession& s, const Json& id) {
  std::lock_guard lock(mu_);
  if (control_ != s.id()) {
    s.Queue(Share(ErrorMessage(id, "release_control: this client is not in control")));
    return;
  }
  control_ = 0;
  BroadcastLocked(Share(ControlMessage(0)));
}

// Stops the running OAC at once (not through the queue). The control
// messages still waiting are dropped first, so that none starts after it.
void Hub::EmergencyStop(WsSession& s) {
  std::vector<Task> dropped;
  {
    std::lock_guard lock(mu_);
    for (auto it = tasks_.begin(); it != tasks_.end();) {
      const bool drop = !it->join && NeedsControl(it->message["type"].get<std::string>());
      if (drop) dropped.push_back(std::move(*it));
      it = drop ? tasks_.erase(it) : it + 1;
    }
  }
  handler_->Stop();
  {
    std::lock_guard lock(mu_);
    const Text stopped = Share({{"type", "stopped"}, {"by", s.id()}});
    BroadcastLocked(stopped);
    if (!s.joined) s.Queue(stopped);
  }
  const std::string by = std::to_string(s.id());
  for (const Task& t : dropped) {
    Deliver(t.client, ErrorMessage(IdOf(t.message), "'" + t.message["type"].get<std::string>() + "' dropped: stop by client " + by));
  }
}

void Hub::Disconnected(int client) {
  std::lock_guard lock(mu_);
  clients_.erase(client);
  if (control_ == client) {
    control_ = 0;
    BroadcastLocked(Share(ControlMessage(0)));
  }
}

// The server owns control, so it stamps `control` into the handler's `state`.
void Hub::Deliver(int client, const Json& m) {
  const bool state = IsType(m, "state");
  Text text = state ? nullptr : Share(m);
  std::lock_guard lock(mu_);
  if (state) {
    Json stamped = m;
    stamped["control"] = control_ ? Json(control_) : Json();
    text = Share(stamped);
  }
  if (client == kBroadcast) return BroadcastLocked(text);
  if (const auto it = clients_.find(client); it != clients_.end()) it->second->Queue(text);
}

void Hub::BroadcastLocked(const Text& text) {
  for (auto& [id, s] : clients_)
    if (s->joined) s->Queue(text);
}

void Hub::Stats(double seconds) {
  std::lock_guard lock(mu_);
  for (auto& [id, s] : clients_) {
    if (!s->joined) continue;
    const std::uint64_t b = s->bytes_out;
    const double rate = seconds > 0 ? double(b - s->stats_bytes) / seconds : 0;
    s->stats_bytes = b;
    s->Queue(Share({{"type", "stats"}, {"bytes_out", b}, {"bytes_per_s", std::llround(rate)}}));
  }
}

void Hub::Enqueue(Task t) {
  {
    std::lock_guard lock(mu_);
    tasks_.push_back(std::move(t));
  }
  cv_.notify_one();
}

// welcome, then the handler's snapshot; the client receives broadcasts from
// the same moment (under mu_), so it misses none and sees none twice.
void Hub::Join(const SessionPtr& s) {
  Json welcome = handler_->Welcome();
  if (!welcome.is_object()) welcome = Json::object();
  std::vector<Json> snapshot = handler_->Snapshot();
  std::lock_guard lock(mu_);
  if (!clients_.contains(s->id())) return;
  welcome["type"] = "welcome";
  welcome["protocol"] = kProtocol;
  welcome["client"] = s->id();
  welcome["role"] = control_ == s->id() ? "pilot" : "viewer";
  welcome["control"] = control_ ? Json(control_) : Json();
  s->Queue(Share(welcome));
  for (Json& m : snapshot) {
    if (IsType(m, "state")) m["control"] = welcome["control"];
    s->Queue(Share(m));
  }
  s->joined = true;
}

void Hub::Run(const Task& t) {
  SessionPtr s;
  {
    std::lock_guard lock(mu_);
    if (const auto it = clients_.find(t.client); it != clients_.end()) s = it->second;
  }
  if (!s) return;  // the client left while its message waited
  try {
    if (t.join) Join(s);
    else handler_->Handle(t.client, t.message, send_);
  } catch (const std::exception& e) {
    Deliver(t.client, ErrorMessage(IdOf(t.message), std::string("internal error: ") + e.what()));
  }
}

void Hub::Work() {
  for (;;) {
    Task t;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return quit_ || !tasks_.empty(); });
      if (quit_) return;
      t = std::move(tasks_.front());
      tasks_.pop_front();
    }
    Run(t);
  }
}

void Hub::Quit() {
  {
    std::lock_guard lock(mu_);
    quit_ = true;
  }
  cv_.notify_all();
}

std::vector<SessionPtr> Hub::Sessions() {
  std::lock_guard lock(mu_);
  std::vector<SessionPtr> v;
  for (auto& [id, s] : clients_) v.push_back(s);
  return v;
}

// ---- HTTP ------------------------------------------------------------------

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(Hub& hub, tcp::socket&& socket) : hub_(hub), stream_(std::move(socket)) {}
  void Run() { net::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->Read(); }); }

 private:
  void Read();
  void OnRead(beast::error_code ec);
  void Upgrade(Request request);
  void Write(Response r);

  Hub& hub_;
  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

void HttpSession::Read() {
  parser_.emplace();
  parser_->header_limit(16 * 1024);
  parser_->body_limit(hub_.options().max_message);
  stream_.expires_after(std::chrono::seconds(30));
  http::async_read(stream_, buffer_, *parser_,
                   [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRead(ec); });
}

void HttpSession::OnRead(beast::error_code ec) {
  if (ec) return (void)stream_.socket().shutdown(tcp::socket::shutdown_both, ec);
  Request request = parser_->release();
  if (!internal::Authorized(request, hub_.token())) return Write(internal::Unauthorized(request));
  if (websocket::is_upgrade(request)) return Upgrade(std::move(request));
  Write(internal::ServeFile(request, hub_.root()));
}

void HttpSession::Upgrade(Request request) {
  if (internal::TargetPath(internal::Std(request.target())) != "/ws")
    return Write(internal::Reply(request, http::status::not_found, "afford pilot: the WebSocket is at /ws\n"));
  stream_.expires_never();
  const auto s = hub_.Add(std::move(stream_));
  if (!s) {
    // stream_ was not moved from when Add refused.
    return Write(internal::Reply(request, http::status::service_unavailable, "afford pilot: too many clients\n"));
  }
  s->Accept(std::move(request));
}

void HttpSession::Write(Response r) {
  auto sp = std::make_shared<Response>(std::move(r));
  http::async_write(stream_, *sp, [self = shared_from_this(), sp](beast::error_code ec, std::size_t) {
    if (ec || sp->need_eof()) return (void)self->stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    self->Read();
  });
}

}  // namespace

// ---- Server ----------------------------------------------------------------

struct Server::Impl {
  explicit Impl(ServerOptions o) : options(std::move(o)), hub(options) {}

  void Accept();
  void ScheduleStats(Clock::time_point last);
  Status Validate() const;

  ServerOptions options;
  net::io_context ioc;  // before everything that holds its executors
  Hub hub;
  std::optional<tcp::acceptor> acceptor;
  std::optional<net::steady_timer> stats;
  std::vector<std::thread> io;
  std::thread worker;
  int port = 0;
  bool started = false, stopped = false;
};

void Server::Impl::Accept() {
  acceptor->async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted || !acceptor->is_open()) return;
    if (!ec) std::make_shared<HttpSession>(hub, std::move(socket))->Run();
    Accept();
  });
}

void Server::Impl::ScheduleStats(Clock::time_point last) {
  stats->expires_at(last + std::chrono::duration_cast<Clock::duration>(
                               std::chrono::duration<double>(options.stats_period_s)));
  stats->async_wait([this, last](beast::error_code ec) {
    if (ec) return;
    const auto now = Clock::now();
    hub.Stats(std::chrono::duration<double>(now - last).count());
    ScheduleStats(now);
  });
}

Status Server::Impl::Validate() const {
  const ServerOptions& o = options;
  if (o.port < 0 || o.port > 65535) return Fail("pilot: port: expected 0..65535, got ", o.port);
  if (o.max_message < 1) return Fail("pilot: max_message: expected a positive byte count");
  if (o.rate < 1) return Fail("pilot: rate: expected a positive message count per second");
  if (o.max_clients < 1) return Fail("pilot: max_clients: expected a positive count");
  if (o.threads < 1) return Fail("pilot: threads: expected at least 1");
  if (!(o.stats_period_s > 0)) return Fail("pilot: stats_period_s: expected a positive number of seconds");
  return {};
}

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}

Server::~Server() { Stop(); }

Status Server::Start(Handler* handler) {
  Impl& m = *impl_;
  if (m.started) return Fail("pilot: the server was started already");
  if (!handler) return Fail("pilot: no handler");
  if (auto st = m.Validate(); !st) return st;
  beast::error_code ec;
  const auto address = net::ip::make_address(m.options.bind, ec);
  if (ec) return Fail("pilot: bind: expected an IP address, got '", m.options.bind, "'");
  std::string token = m.options.token;
  if (token.empty() && m.options.bind != "127.0.0.1") token = RandomToken();
  m.hub.Configure(handler, token, m.options.web_root.empty() ? WebRoot() : m.options.web_root);
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(m.options.port));
  tcp::acceptor& a = m.acceptor.emplace(m.ioc);
  a.open(endpoint.protocol(), ec);
  if (!ec) a.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) a.bind(endpoint, ec);
  if (!ec) a.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    return Fail("pilot: cannot listen on ", m.options.bind, ":", m.options.port, ": ", ec.message());
  m.port = a.local_endpoint().port();
  m.started = true;
  m.Accept();
  m.stats.emplace(m.ioc);
  m.ScheduleStats(Clock::now());
  for (int i = 0; i < m.options.threads; ++i) m.io.emplace_back([&m] { m.ioc.run(); });
  m.worker = std::thread([&m] { m.hub.Work(); });
  return {};
}

void Server::Stop() {
  Impl& m = *impl_;
  if (!m.started || m.stopped) return;
  m.stopped = true;
  m.hub.handler()->Stop();
  m.hub.Quit();
  m.worker.join();
  net::post(m.ioc, [&m] {
    beast::error_code ec;
    m.acceptor->close(ec);
    m.stats->cancel();
  });
  for (const auto& s : m.hub.Sessions()) s->Close();
  // The threads end when the close handshakes are done; a peer that does not
  // answer is cut off after a second.
  for (int i = 0; i < 100 && !m.ioc.stopped(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  m.ioc.stop();
  for (auto& t : m.io) t.join();
}

int Server::port() const { return impl_->port; }
const std::string& Server::token() const { return impl_->hub.token(); }
const ServerOptions& Server::options() const { return impl_->options; }

std::string Server::url() const {
  const std::string& b = impl_->options.bind;
  const std::string host = b.find(':') != std::string::npos ? "[" + b + "]" : b;
  std::string u = "http://" + host + ":" + std::to_string(impl_->port) + "/";
  if (!token().empty()) u += "?token=" + token();
  return u;
}

}  // namespace afford::pilot

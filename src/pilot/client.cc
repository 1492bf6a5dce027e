#include "pilot/client.h"

#include <chrono>

#include "pilot/beast.h"

namespace afford::pilot::internal {
namespace {

using Clock = std::chrono::steady_clock;

std::chrono::milliseconds Ms(double seconds) {
  return std::chrono::milliseconds(static_cast<long>(std::max(0.0, seconds) * 1000));
}

// Runs one asynchronous operation on `ioc` to completion: `start` gets the
// completion handler; the stream's timer closes the socket after `timeout`.
template <class Start>
beast::error_code RunOne(net::io_context& ioc, beast::tcp_stream& stream, double timeout_s, Start start) {
  beast::error_code result = net::error::would_block;
  stream.expires_after(Ms(timeout_s));
  start([&result](beast::error_code ec, auto&&...) { result = ec; });
  ioc.restart();
  ioc.run();
  return result;
}

Status Connect(net::io_context& ioc, beast::tcp_stream& stream, const std::string& host, int port,
               double timeout_s) {
  beast::error_code ec;
  const auto address = net::ip::make_address(host, ec);
  if (ec) return Fail("client: expected an IP address, got '", host, "'");
  const tcp::endpoint endpoint(address, static_cast<unsigned short>(port));
  ec = RunOne(ioc, stream, timeout_s, [&](auto h) { stream.async_connect(endpoint, h); });
  if (ec) return Fail("client: connect to ", host, ":", port, ": ", ec.message());
  return {};
}

}  // namespace

Result<HttpResult> HttpGet(const std::string& host, int port, const std::string& target,
                           const std::string& bearer, double timeout_s, const std::string& accept_encoding) {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  if (auto st = Connect(ioc, stream, host, port, timeout_s); !st) return st.error();
  http::request<http::empty_body> req{http::verb::get, target, 11};
  req.set(http::field::host, host);
  if (!bearer.empty()) req.set(http::field::authorization, "Bearer " + bearer);
  if (!accept_encoding.empty()) req.set(http::field::accept_encoding, accept_encoding);
  req.keep_alive(false);
  auto ec = RunOne(ioc, stream, timeout_s, [&](auto h) { http::async_write(stream, req, h); });
  if (ec) return Fail("client: GET ", target, ": ", ec.message());
  beast::flat_buffer buffer;
  http::response<http::string_body> res;
  ec = RunOne(ioc, stream, timeout_s, [&](auto h) { http::async_read(stream, buffer, res, h); });
  if (ec) return Fail("client: GET ", target, ": ", ec.message());
  return HttpResult{int(res.result_int()), std::string(res[http::field::content_type]), res.body(),
                    std::string(res[http::field::content_encoding])};
}

struct Client::Impl {
  net::io_context ioc;
  websocket::stream<beast::tcp_stream> ws{ioc};
  beast::flat_buffer buffer;
  beast::tcp_stream& tcp() { return beast::get_lowest_layer(ws); }
};

Client::Client() : impl_(std::make_unique<Impl>()) {}
Client::~Client() = default;

Status Client::Connect(const std::string& host, int port, const std::string& target, const std::string& bearer,
                       double timeout_s) {
  Impl& m = *impl_;
  if (auto st = internal::Connect(m.ioc, m.tcp(), host, port, timeout_s); !st) return st;
  if (!bearer.empty())
    m.ws.set_option(websocket::stream_base::decorator(
        [bearer](websocket::request_type& r) { r.set(http::field::authorization, "Bearer " + bearer); }));
  websocket::response_type res;
  const std::string authority = host + ":" + std::to_string(port);
  auto ec = RunOne(m.ioc, m.tcp(), timeout_s, [&](auto h) { m.ws.async_handshake(res, authority, target, h); });
  if (ec == websocket::error::upgrade_declined) return Fail("HTTP ", res.result_int());
  if (ec) return Fail("client: upgrade at ", target, ": ", ec.message());
  return {};
}

Status Client::SendText(const std::string& text, double timeout_s) {
  Impl& m = *impl_;
  m.ws.text(true);
  auto ec = RunOne(m.ioc, m.tcp(), timeout_s, [&](auto h) { m.ws.async_write(net::buffer(text), h); });
  if (ec) return Fail("client: send: ", ec.message());
  return {};
}

Status Client::Send(const Json& message, double timeout_s) { return SendText(message.dump(), timeout_s); }

Result<Json> Client::Receive(double timeout_s) {
  Impl& m = *impl_;
  m.buffer.consume(m.buffer.size());
  auto ec = RunOne(m.ioc, m.tcp(), timeout_s, [&](auto h) { m.ws.async_read(m.buffer, h); });
  if (ec == websocket::error::closed) return Fail("closed (code ", int(m.ws.reason().code), ")");
  if (ec == beast::error::timeout) return Fail("timeout");
  if (ec) return Fail("client: receive: ", ec.message());
  Json j = Json::parse(beast::buffers_to_string(m.buffer.data()), nullptr, false);
  if (j.is_discarded()) return Fail("client: the server sent a message that is not JSON");
  return j;
}

Result<Json> Client::ReceiveType(std::string_view type, double timeout_s) {
  const auto end = Clock::now() + Ms(timeout_s);
  for (;;) {
    const double left = std::chrono::duration<double>(end - Clock::now()).count();
    auto r = Receive(left);
    if (!r) return r;
    if (r->is_object() && r->value("type", Json()) == Json(std::string(type))) return r;
  }
}

void Client::Close() {
  Impl& m = *impl_;
  if (!m.ws.is_open()) return;
  (void)RunOne(m.ioc, m.tcp(), 5, [&](auto h) { m.ws.async_close(websocket::close_code::normal, h); });
}

int Client::close_code() const { return int(impl_->ws.reason().code); }

}  // namespace afford::pilot::internal

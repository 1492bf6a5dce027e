// pilot/client.h — a blocking client of the pilot server (private to
// src/pilot): one WebSocket, or one HTTP GET, each call with a timeout. The
// server tests and the load test (load.cc) speak to the server through it.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "afford/core/result.h"
#include "afford/pilot/handler.h"

namespace afford::pilot::internal {

struct HttpResult {
  int status = 0;
  std::string content_type, body, content_encoding;
};

// GET `target` ("/", "/app.js?token=…"); `bearer` adds "Authorization: Bearer",
// `accept_encoding` an Accept-Encoding header.
Result<HttpResult> HttpGet(const std::string& host, int port, const std::string& target,
                           const std::string& bearer = "", double timeout_s = 10,
                           const std::string& accept_encoding = "");

class Client {
 public:
  Client();
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Connects and upgrades at `target`; a refused upgrade fails with
  // "HTTP <status>".
  Status Connect(const std::string& host, int port, const std::string& target = "/ws",
                 const std::string& bearer = "", double timeout_s = 10);
  Status SendText(const std::string& text, double timeout_s = 10);
  Status Send(const Json& message, double timeout_s = 10);
  // The next message; fails with "timeout", "closed (code N)" or the socket's
  // error. After a failure the connection is unusable.
  Result<Json> Receive(double timeout_s = 10);
  // The next message of `type`, skipping the others; within timeout_s in all.
  Result<Json> ReceiveType(std::string_view type, double timeout_s = 10);
  // Sends a normal close frame and waits for the server's.
  void Close();
  // The close code the server sent (0 = none yet).
  int close_code() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace afford::pilot::internal

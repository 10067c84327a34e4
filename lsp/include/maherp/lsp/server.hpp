// The language server: JSON-RPC requests and notifications in, responses and diagnostics out.
// Fast checks are answered on the calling thread; the composite consistency pass runs on a worker
// thread. A newer version of its document (or closing it) cancels a running pass, and a result
// for a document version that has since changed is never published.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <istream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <thread>

#include <nlohmann/json.hpp>

#include "maherp/lsp/analysis.hpp"
#include "maherp/lsp/features.hpp"

namespace maherp::lsp {

struct server_options {
  bool consistency = true;        // run the consistency pass at all
  bool async_consistency = true;  // on the worker thread (false: inline, after the fast publish)
  compiler::consistency_budget budget;
};

class server {
 public:
  // `send` receives every outgoing message (responses and notifications), one call at a time.
  using send_fn = std::function<void(const nlohmann::json&)>;
  explicit server(send_fn send, server_options opts = {});
  ~server();
  server(const server&) = delete;
  server& operator=(const server&) = delete;

  // One message body as read from the transport (malformed JSON gets a parse error response).
  void handle_body(std::string_view body);
  void handle(const nlohmann::json& message);

  bool exited() const { return exited_; }
  // The process exit status the protocol asks for: 0 after shutdown, else 1.
  int exit_code() const { return shutdown_ ? 0 : 1; }
  // Blocks until the worker has no pending or running consistency pass.
  void wait_idle();
  // Stops the worker (idempotent).
  void stop();

  // The latest analysis of an open document (the consistency one when it is of the current
  // version).
  std::shared_ptr<const document_analysis> current(const std::string& uri) const;

 private:
  struct document {
    std::int64_t version = 0;
    std::string text;
    std::shared_ptr<const document_analysis> fast;
    std::shared_ptr<const document_analysis> full;  // may be of an older version
  };
  struct job {
    std::string uri;
    std::int64_t version = 0;
    std::string text;
  };

  nlohmann::json dispatch(const std::string& method, const nlohmann::json& params, bool& respond);
  void send(const nlohmann::json& message);
  void update(const std::string& uri, std::int64_t version, std::string text);
  void publish(const document_analysis& a);
  void worker_loop();

  send_fn send_;
  server_options opts_;
  std::mutex send_mutex_;
  mutable std::mutex state_mutex_;
  std::condition_variable work_cv_;
  std::condition_variable idle_cv_;
  std::map<std::string, document> documents_;
  std::map<std::string, job> pending_;
  bool running_job_ = false;
  std::string running_uri_;  // the document of the running pass
  // Abandons the running pass: set when its document changes or closes, or the server stops.
  std::atomic<bool> cancel_running_{false};
  bool stopping_ = false;
  bool initialized_ = false;
  bool shutdown_ = false;
  bool exited_ = false;
  std::thread worker_;
};

// Serves the protocol on `in`/`out` until `exit` or the end of `in`; returns the exit status.
int run_stdio(std::istream& in, std::ostream& out, const server_options& opts = {});

// The folder of a file:// URI's path ("." for any other URI).
std::string task_dir_of(const std::string& uri);

}  // namespace maherp::lsp

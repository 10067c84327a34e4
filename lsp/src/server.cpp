// Request dispatch, document versions and the consistency worker of the language server.
#include "maherp/lsp/server.hpp"

#include <exception>
#include <string_view>
#include <vector>

#include "maherp/lsp/features.hpp"
#include "maherp/lsp/transport.hpp"
#include "maherp/version.hpp"

namespace maherp::lsp {

using nlohmann::json;

namespace {

// Invalid UTF-8 can only come from our own texts; it is replaced rather than thrown on.
std::string dump(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

const json& need(const json& obj, const char* key) {
  if (!obj.is_object() || !obj.contains(key))
    throw request_error(invalid_params, std::string("missing '") + key + "'");
  return obj.at(key);
}

std::string need_string(const json& obj, const char* key) {
  const json& v = need(obj, key);
  if (!v.is_string())
    throw request_error(invalid_params, std::string("'") + key + "' must be a string");
  return v.get<std::string>();
}

std::int64_t need_integer(const json& obj, const char* key) {
  const json& v = need(obj, key);
  if (!v.is_number_integer())
    throw request_error(invalid_params, std::string("'") + key + "' must be an integer");
  return v.get<std::int64_t>();
}

std::string uri_of(const json& params) {
  return need_string(need(params, "textDocument"), "uri");
}

int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// The requests on one open document: each method's name, its handler, and what it adds to the
// capabilities `initialize` announces. Dispatch and the announced capabilities both come from this
// table, so that a method is named once.
struct document_request {
  const json& params;
  const document_analysis& analysis;  // the fast analysis of the current version
  const document_analysis* full;      // the consistency analysis, when it is of that version
  std::uint32_t offset = 0;           // where `position` points (methods at a position only)
};

struct document_method {
  std::string_view name;
  bool at_position;  // reads params.position (a position outside the document: a null result)
  json (*handle)(const document_request&);
  json (*capability)();  // merged into the capabilities
};

const std::vector<document_method>& document_methods() {
  static const std::vector<document_method> table = {
      {"textDocument/hover", true,
       [](const document_request& r) { return hover(r.analysis, r.full, r.offset); },
       [] {
         return json{{"hoverProvider", true}};
       }},
      {"textDocument/definition", true,
       [](const document_request& r) { return definition(r.analysis, r.offset); },
       [] {
         return json{{"definitionProvider", true}};
       }},
      {"textDocument/references", true,
       [](const document_request& r) {
         bool decl = true;
         if (r.params.contains("context") && r.params["context"].is_object() &&
             r.params["context"].contains("includeDeclaration"))
           decl = r.params["context"]["includeDeclaration"].get<bool>();
         return references(r.analysis, r.offset, decl);
       },
       [] {
         return json{{"referencesProvider", true}};
       }},
      {"textDocument/prepareRename", true,
       [](const document_request& r) { return prepare_rename(r.analysis, r.offset); },
       [] {
         return json{{"renameProvider", {{"prepareProvider", true}}}};
       }},
      {"textDocument/rename", true,
       [](const document_request& r) {
         return rename(r.analysis, r.offset, need_string(r.params, "newName"));
       },
       [] {
         return json{{"renameProvider", json::object()}};
       }},
      {"textDocument/documentSymbol", false,
       [](const document_request& r) { return document_symbols(r.analysis); },
       [] {
         return json{{"documentSymbolProvider", true}};
       }},
      {"textDocument/foldingRange", false,
       [](const document_request& r) { return folding_ranges(r.analysis); },
       [] {
         return json{{"foldingRangeProvider", true}};
       }},
      {"textDocument/completion", true,
       [](const document_request& r) { return completion(r.analysis, r.offset); },
       [] {
         return json{{"completionProvider", {{"triggerCharacters", {":", "|", ">"}}}}};
       }},
      {"textDocument/formatting", false,
       [](const document_request& r) { return formatting(r.analysis); },
       [] {
         return json{{"documentFormattingProvider", true}};
       }},
      {"textDocument/semanticTokens/full", false,
       [](const document_request& r) { return semantic_tokens(r.analysis); },
       [] {
         return json{
             {"semanticTokensProvider", {{"legend", semantic_tokens_legend()}, {"full", true}}}};
       }},
  };
  return table;
}

const document_method* find_document_method(std::string_view name) {
  for (const auto& m : document_methods())
    if (m.name == name) return &m;
  return nullptr;
}

// What `initialize` announces: the encoding and full-document sync (didOpen, didChange, didClose
// below), and each document method's contribution.
json capabilities() {
  json c = {{"positionEncoding", "utf-16"},
            {"textDocumentSync", {{"openClose", true}, {"change", 1}}}};
  for (const auto& m : document_methods()) c.merge_patch(m.capability());
  return c;
}

}  // namespace

std::string task_dir_of(const std::string& uri) {
  constexpr std::string_view scheme = "file://";
  if (uri.compare(0, scheme.size(), scheme) != 0) return ".";
  std::string path;
  for (std::size_t i = scheme.size(); i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
      path += static_cast<char>(hex(uri[i + 1]) * 16 + hex(uri[i + 2]));
      i += 2;
    } else {
      path += uri[i];
    }
  }
  auto slash = path.rfind('/');
  if (slash == std::string::npos || slash == 0) return slash == 0 ? "/" : ".";
  return path.substr(0, slash);
}

server::server(send_fn send, server_options opts) : send_(std::move(send)), opts_(opts) {
  if (opts_.consistency && opts_.async_consistency)
    worker_ = std::thread([this] { worker_loop(); });
}

server::~server() {
  stop();
}

void server::stop() {
  {
    std::lock_guard lock(state_mutex_);
    stopping_ = true;
    pending_.clear();
    cancel_running_ = true;
  }
  work_cv_.notify_all();
  idle_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void server::wait_idle() {
  std::unique_lock lock(state_mutex_);
  idle_cv_.wait(lock, [&] { return stopping_ || (pending_.empty() && !running_job_); });
}

std::shared_ptr<const document_analysis> server::current(const std::string& uri) const {
  std::lock_guard lock(state_mutex_);
  auto it = documents_.find(uri);
  if (it == documents_.end()) return nullptr;
  const auto& d = it->second;
  if (d.full && d.full->version == d.version) return d.full;
  return d.fast;
}

void server::send(const json& message) {
  std::lock_guard lock(send_mutex_);
  send_(message);
}

void server::publish(const document_analysis& a) {
  send({{"jsonrpc", "2.0"},
        {"method", "textDocument/publishDiagnostics"},
        {"params", diagnostics_params(a)}});
}

void server::update(const std::string& uri, std::int64_t version, std::string text) {
  analysis_options ao;
  ao.task_dir = task_dir_of(uri);
  ao.budget = opts_.budget;
  auto fast = analyse(uri, version, text, ao);
  {
    // Published under the lock that the worker's publication takes too: once this version's
    // diagnostics are out, no older version's can follow them.
    std::lock_guard lock(state_mutex_);
    auto& d = documents_[uri];
    d.version = version;
    d.fast = fast;
    d.text = text;
    pending_.erase(uri);  // a pass for an older version would be discarded anyway
    if (running_job_ && running_uri_ == uri) cancel_running_ = true;
    publish(*fast);
  }
  if (!opts_.consistency || !needs_consistency(*fast)) return;
  if (!opts_.async_consistency) {
    ao.consistency = true;
    auto full = analyse(uri, version, std::move(text), ao);
    std::lock_guard lock(state_mutex_);
    documents_[uri].full = full;
    publish(*full);
    return;
  }
  {
    std::lock_guard lock(state_mutex_);
    pending_[uri] = job{uri, version, std::move(text)};
  }
  work_cv_.notify_one();
}

void server::worker_loop() {
  for (;;) {
    job j;
    {
      std::unique_lock lock(state_mutex_);
      work_cv_.wait(lock, [&] { return stopping_ || !pending_.empty(); });
      if (stopping_) return;
      auto it = pending_.begin();
      j = std::move(it->second);
      pending_.erase(it);
      running_job_ = true;
      running_uri_ = j.uri;
      cancel_running_ = false;
    }
    std::shared_ptr<const document_analysis> full;
    try {
      analysis_options ao;
      ao.task_dir = task_dir_of(j.uri);
      ao.budget = opts_.budget;
      ao.consistency = true;
      ao.cancel = &cancel_running_;
      full = analyse(j.uri, j.version, std::move(j.text), ao);
    } catch (const std::exception&) {
      // Cancelled (a newer version is pending or the document closed), or failed: the fast
      // diagnostics stay; a failure here must not end the server.
      full = nullptr;
    }
    {
      std::lock_guard lock(state_mutex_);
      auto it = documents_.find(j.uri);
      // A newer version arrived while the pass ran: its result no longer describes the text.
      if (full && it != documents_.end() && it->second.version == j.version && !stopping_) {
        it->second.full = full;
        publish(*full);
      }
      running_job_ = false;
    }
    idle_cv_.notify_all();
  }
}

void server::handle_body(std::string_view body) {
  json message = json::parse(body.begin(), body.end(), nullptr, false);
  if (message.is_discarded()) {
    send({{"jsonrpc", "2.0"},
          {"id", nullptr},
          {"error", {{"code", parse_error}, {"message", "malformed JSON"}}}});
    return;
  }
  handle(message);
}

void server::handle(const json& message) {
  if (!message.is_object() || !message.contains("method") || !message["method"].is_string()) {
    // A response from the client (to a request we never send) is ignored; anything else is invalid.
    if (message.is_object() && message.contains("id") &&
        (message.contains("result") || message.contains("error")))
      return;
    json id = message.is_object() && message.contains("id") &&
                      (message["id"].is_number_integer() || message["id"].is_string())
                  ? message["id"]
                  : json(nullptr);
    send({{"jsonrpc", "2.0"},
          {"id", id},
          {"error", {{"code", invalid_request}, {"message", "not a JSON-RPC request"}}}});
    return;
  }
  const std::string method = message["method"].get<std::string>();
  const bool is_request = message.contains("id");
  json id = is_request ? message["id"] : json(nullptr);
  if (is_request && !id.is_number_integer() && !id.is_string()) {
    send({{"jsonrpc", "2.0"},
          {"id", nullptr},
          {"error", {{"code", invalid_request}, {"message", "bad request id"}}}});
    return;
  }
  const json params = message.contains("params") ? message["params"] : json::object();
  bool respond = is_request;
  try {
    json result = dispatch(method, params, respond);
    if (respond) send({{"jsonrpc", "2.0"}, {"id", id}, {"result", result}});
  } catch (const request_error& e) {
    if (is_request)
      send({{"jsonrpc", "2.0"}, {"id", id}, {"error", {{"code", e.code}, {"message", e.what()}}}});
  } catch (const json::exception& e) {
    // A parameter of the wrong type deep inside the params object.
    if (is_request)
      send({{"jsonrpc", "2.0"},
            {"id", id},
            {"error", {{"code", invalid_params}, {"message", e.what()}}}});
  } catch (const std::exception& e) {
    if (is_request)
      send({{"jsonrpc", "2.0"},
            {"id", id},
            {"error", {{"code", internal_error}, {"message", e.what()}}}});
  }
}

json server::dispatch(const std::string& method, const json& params, bool& respond) {
  const bool is_request = respond;
  if (method == "exit") {
    exited_ = true;
    stop();
    respond = false;
    return nullptr;
  }
  if (method == "initialize") {
    initialized_ = true;
    return {{"capabilities", capabilities()},
            {"serverInfo", {{"name", "maherp"}, {"version", std::string(maherp::version)}}}};
  }
  if (!initialized_) {
    if (!is_request) return nullptr;
    throw request_error(server_not_initialized, "the server is not initialized");
  }
  if (shutdown_ && is_request) throw request_error(invalid_request, "the server is shut down");
  if (method == "shutdown") {
    shutdown_ = true;
    stop();
    return nullptr;
  }
  if (method == "initialized" || method.rfind("$/", 0) == 0 || method == "textDocument/didSave")
    return nullptr;
  if (method == "textDocument/didOpen") {
    const json& td = need(params, "textDocument");
    update(need_string(td, "uri"), td.contains("version") ? need_integer(td, "version") : 0,
           need_string(td, "text"));
    return nullptr;
  }
  if (method == "textDocument/didChange") {
    const json& td = need(params, "textDocument");
    std::string uri = need_string(td, "uri");
    const json& changes = need(params, "contentChanges");
    if (!changes.is_array())
      throw request_error(invalid_params, "'contentChanges' must be an array");
    std::string text;
    {
      std::lock_guard lock(state_mutex_);
      auto it = documents_.find(uri);
      if (it == documents_.end()) return nullptr;  // a change to a document never opened
      text = it->second.text;
    }
    for (const auto& c : changes) {
      if (c.contains("range")) {
        // An incremental change, though full sync was announced: applied all the same.
        line_index li(text);
        const json& r = c.at("range");
        auto b = li.to_offset(need_integer(r.at("start"), "line"),
                              need_integer(r.at("start"), "character"));
        auto e =
            li.to_offset(need_integer(r.at("end"), "line"), need_integer(r.at("end"), "character"));
        if (!b || !e || *e < *b)
          throw request_error(invalid_params, "change range outside the document");
        text = text.substr(0, *b) + need_string(c, "text") + text.substr(*e);
      } else {
        text = need_string(c, "text");
      }
    }
    update(uri, td.contains("version") ? need_integer(td, "version") : 0, std::move(text));
    return nullptr;
  }
  if (method == "textDocument/didClose") {
    std::string uri = uri_of(params);
    {
      std::lock_guard lock(state_mutex_);
      documents_.erase(uri);
      pending_.erase(uri);
      if (running_job_ && running_uri_ == uri) cancel_running_ = true;
    }
    send({{"jsonrpc", "2.0"},
          {"method", "textDocument/publishDiagnostics"},
          {"params", {{"uri", uri}, {"diagnostics", json::array()}}}});
    return nullptr;
  }
  if (method.rfind("textDocument/", 0) != 0) {
    if (!is_request) return nullptr;  // unknown notifications are ignored
    throw request_error(method_not_found, "unknown method '" + method + "'");
  }

  // Requests on one document.
  const document_method* m = find_document_method(method);
  if (!m) {
    if (!is_request) return nullptr;
    throw request_error(method_not_found, "unknown method '" + method + "'");
  }
  std::string uri = uri_of(params);
  std::shared_ptr<const document_analysis> a;
  std::shared_ptr<const document_analysis> full;
  {
    std::lock_guard lock(state_mutex_);
    auto it = documents_.find(uri);
    if (it == documents_.end())
      throw request_error(invalid_params, "document '" + uri + "' is not open");
    a = it->second.fast;
    if (it->second.full && it->second.full->version == it->second.version) full = it->second.full;
  }
  document_request r{params, *a, full.get()};
  if (m->at_position) {
    const json& pos = need(params, "position");
    auto offset = a->lines.to_offset(need_integer(pos, "line"), need_integer(pos, "character"));
    if (!offset) return nullptr;  // a position outside the document names nothing
    r.offset = *offset;
  }
  return m->handle(r);
}

int run_stdio(std::istream& in, std::ostream& out, const server_options& opts) {
  // An input stream tied to the output (std::cin is tied to std::cout) flushes the output before
  // every read, on this thread and outside the lock below, while the worker may be writing to it:
  // a data race on the output's buffer that can lose or garble messages. Every message is flushed
  // as it is written, so the tie is not needed; it is undone here and restored on return.
  struct untie {
    std::istream& in;
    std::ostream* was = in.tie(nullptr);
    ~untie() { in.tie(was); }
  } untied{in};
  // The worker thread publishes too: every write of a framed message holds this lock.
  std::mutex out_mutex;
  auto write = [&](const json& m) {
    std::lock_guard lock(out_mutex);
    write_message(out, dump(m));
  };
  server s(write, opts);
  std::string body, error;
  for (;;) {
    auto st = read_message(in, body, error);
    if (st == read_status::eof) break;
    if (st == read_status::bad_header) {
      write({{"jsonrpc", "2.0"},
             {"id", nullptr},
             {"error", {{"code", parse_error}, {"message", error}}}});
      continue;
    }
    s.handle_body(body);
    if (s.exited()) return s.exit_code();
  }
  s.stop();
  return 0;
}

}  // namespace maherp::lsp

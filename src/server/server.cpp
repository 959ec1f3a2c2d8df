// The HTTP transport: cpp-httplib routes to the endpoint functions of
// api.h, the static front end, and JSON errors for everything refused.
#include "mannequin/server/server.h"

#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "api.h"
#include "mannequin/core/error.h"
#include "mannequin/interpret/interpreter.h"
#include "mannequin/study/study_api.h"

// After Eigen: httplib.h includes <resolv.h>, whose `_res` macro breaks
// Eigen's headers parsed after it.
#include <httplib.h>

namespace mannequin::server {

namespace {

namespace fs = std::filesystem;

// The API's routes and the methods each accepts: anything else under /api
// answers 404 (unknown route) or 405 (known route, other method).
const std::map<std::string, std::string>& apiRoutes() {
  static const std::map<std::string, std::string> routes = {
      {"/api/interpret", "POST"},   {"/api/trace", "POST"},           {"/api/export", "POST"},
      {"/api/health", "GET, HEAD"}, {"/api/study", "GET, HEAD"},      {"/api/study/plan", "GET, HEAD"},
      {"/api/study/sessions", "POST"}};
  return routes;
}

std::string routeList() {
  std::string list;
  for (const auto& [path, methods] : apiRoutes()) list += (list.empty() ? "" : ", ") + methods + " " + path;
  return list;
}

void send(httplib::Response& res, const Reply& reply) {
  res.status = reply.status;
  res.set_content(reply.body, reply.content_type);
  if (!reply.filename.empty()) {
    res.set_header("Content-Disposition", "attachment; filename=\"" + reply.filename + "\"");
  }
}

void sendError(httplib::Response& res, int status, const std::string& message) {
  send(res, errorReply(status, message));
}

// The answer for an exception escaping an endpoint: HttpError and InputError
// are the client's doing (4xx); anything else is ours (500, logged).
void sendException(const httplib::Request& req, httplib::Response& res, std::exception_ptr error) {
  try {
    std::rethrow_exception(error);
  } catch (const HttpError& e) {
    sendError(res, e.status(), e.what());
  } catch (const InputError& e) {
    sendError(res, 400, e.what());
  } catch (const std::exception& e) {
    std::cerr << "server: internal error on " << req.method << " " << req.path << ": " << e.what() << std::endl;
    sendError(res, 500, std::string("internal error: ") + e.what() +
                            "; the server carries on, and the same request will likely fail again (please report it)");
  } catch (...) {
    std::cerr << "server: unknown internal error on " << req.method << " " << req.path << std::endl;
    sendError(res, 500, "internal error; the server carries on (please report it)");
  }
}

// Runs an endpoint; nothing it throws reaches httplib.
template <class Endpoint>
void guarded(const httplib::Request& req, httplib::Response& res, Endpoint&& endpoint) {
  try {
    endpoint();
  } catch (...) {
    sendException(req, res, std::current_exception());
  }
}

// Which bodies an endpoint reads: JSON only (the sketch and pose
// endpoints), or any file, whose format is told by its content (/api/trace).
enum class BodyKind { kJson, kFile };

// The request body, read through httplib's content reader so that only a
// body of the right kind within the limit is kept, and the size limit holds
// for chunked bodies too (httplib's own limit checks Content-Length only).
std::string readBody(const httplib::Request& req, httplib::Response& res,
                     const httplib::ContentReader& reader, std::size_t max_bytes, BodyKind kind) {
  const std::string content_type = req.get_header_value("Content-Type");
  const bool accepted = kind == BodyKind::kFile || isJsonContentType(content_type);
  std::string body;
  bool too_large = false;
  // A body refused (not JSON, or past the limit) is read on and dropped, up
  // to a bound, so that a client still sending gets to read the answer
  // instead of a reset connection.
  const std::size_t max_dropped_bytes = 4 * max_bytes;
  std::size_t dropped_bytes = 0;
  const auto receive = [&](const char* data, std::size_t length) {
    if (accepted && !too_large && body.size() + length <= max_bytes) {
      body.append(data, length);
      return true;
    }
    too_large = too_large || accepted;
    body.clear();
    dropped_bytes += length;
    return dropped_bytes <= max_dropped_bytes;
  };
  bool read = false;
  if (req.is_multipart_form_data()) {
    read = reader([](const httplib::MultipartFormData&) { return true; },
                  [&](const char* data, std::size_t length) { return receive(data, length); });
  } else {
    read = reader(receive);
  }
  // Gave up reading: the rest of the body is still on the wire. (httplib
  // adds the header itself when the client asked to close.)
  if (!read && req.get_header_value("Connection") != "close") res.set_header("Connection", "close");
  if (!accepted) {
    throw HttpError(415, "the body must be JSON sent with the header Content-Type: application/json, not \"" +
                             (content_type.empty() ? std::string("(none)") : content_type) + "\"");
  }
  if (too_large || res.status == 413) {
    throw HttpError(
        413, "the request body is larger than the limit of " + std::to_string(max_bytes) +
                 " bytes; " +
                 (kind == BodyKind::kJson ? "send a smaller sketch (fewer or simpler strokes)"
                                          : "send a smaller file (scale the image down)"));
  }
  if (!read) throw HttpError(400, "could not read the request body (connection closed or timed out)");
  return body;
}

constexpr const char* kFrontEndMissingPage = R"(<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>mannequin: front end not built</title></head>
<body style="font-family: sans-serif; max-width: 40em; margin: 3em auto">
<h1>The front end is not built</h1>
<p>The server is running and its API answers (try <a href="api/health">/api/health</a>),
but the web app it serves has not been built into this server's web folder.</p>
<p>Build it with <code>make build</code> in the repository (it runs
<code>scripts/build-web.sh</code>, which needs Node and npm; <code>make run</code>
builds and starts everything), then reload this page. A server started by hand takes
the folder with <code>mannequin serve --web DIR</code>.</p>
</body></html>
)";

std::string reasonForBindFailure(int error) {
  switch (error) {
    case EADDRINUSE:
      return "the port is already in use (is another server running?); choose another port";
    case EACCES:
      return "permission denied (ports below 1024 need privileges); choose a port above 1024";
    case EADDRNOTAVAIL:
      return "the address is not one of this machine's";
    case 0:
      return "the host name could not be resolved or bound";
    default:
      return std::strerror(error);
  }
}

}  // namespace

bool ServerLimits::isValid(std::string* why) const {
  const auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (max_body_bytes < 1) return fail("limits.max_body_bytes must be at least 1");
  if (max_strokes < 1) return fail("limits.max_strokes must be at least 1");
  if (max_points < 1) return fail("limits.max_points must be at least 1");
  return true;
}

int defaultWorkerThreads() { return std::max(4, static_cast<int>(std::thread::hardware_concurrency())); }

int defaultConcurrentInterpretations() { return std::max(1, static_cast<int>(std::thread::hardware_concurrency())); }

bool ServerOptions::isValid(std::string* why) const {
  const auto fail = [&](const std::string& message) {
    if (why) *why = message;
    return false;
  };
  if (host.empty()) return fail("host is empty; use 127.0.0.1 for this machine only, 0.0.0.0 for every interface");
  if (port < 0 || port > 65535) return fail("port " + std::to_string(port) + " is not in 0..65535 (0: any free port)");
  if (worker_threads < 1 || worker_threads > 1024) return fail("worker_threads must be in 1..1024");
  if (max_concurrent_interpretations < 1) return fail("max_concurrent_interpretations must be at least 1");
  if (keep_alive_timeout_s < 0) return fail("keep_alive_timeout_s must not be negative");
  return limits.isValid(why);
}

struct Server::Impl {
  Impl(const ServerOptions& o, std::shared_ptr<interpret::Interpreter> interpreter)
      : options(o), interpreter(std::move(interpreter), o.max_concurrent_interpretations) {}

  ServerOptions options;
  SharedInterpreter interpreter;
  httplib::Server http;
  std::thread listener;
  std::mutex lifecycle;  // start() and stop() take turns
  bool started = false;
  int port = -1;
  std::unique_ptr<study::StudyApi> study;  // null without a study database

  void addRoutes();
  void addStudyRoutes();
  void addStaticFiles();
  void addErrorHandling();
};

void Server::Impl::addRoutes() {
  http.Post("/api/interpret", [this](const httplib::Request& req, httplib::Response& res,
                                     const httplib::ContentReader& reader) {
    guarded(req, res, [&] {
      const std::string body =
          readBody(req, res, reader, options.limits.max_body_bytes, BodyKind::kJson);
      const InterpretQuery query{req.get_param_value("fit"), req.get_param_value("alternatives")};
      send(res, interpretReply(body, query, options.limits, interpreter));
    });
  });
  http.Post("/api/export", [this](const httplib::Request& req, httplib::Response& res,
                                  const httplib::ContentReader& reader) {
    guarded(req, res, [&] {
      const std::string body =
          readBody(req, res, reader, options.limits.max_body_bytes, BodyKind::kJson);
      send(res, exportReply(req.get_param_value("format"), body));
    });
  });
  http.Post("/api/trace", [this](const httplib::Request& req, httplib::Response& res,
                                 const httplib::ContentReader& reader) {
    guarded(req, res, [&] {
      const std::string body =
          readBody(req, res, reader, options.limits.max_body_bytes, BodyKind::kFile);
      // Decoding and tracing a photo takes as much CPU and memory as an
      // interpretation, so it waits for the same slots.
      send(res, interpreter.inSlot([&] { return traceReply(body, options.limits); }));
    });
  });
  http.Get("/api/health", [this](const httplib::Request& req, httplib::Response& res) {
    guarded(req, res, [&] { send(res, jsonReply(healthJson(options, interpreter.metadata()))); });
  });

  addStudyRoutes();

  // Everything else under /api: the handlers above match first.
  const auto unknown = [](const httplib::Request& req, httplib::Response& res) {
    const auto route = apiRoutes().find(req.path);
    if (route == apiRoutes().end()) {
      sendError(res, 404, "no API route " + req.path + "; the routes are " + routeList());
    } else if (req.method == "OPTIONS") {
      res.status = 204;
      res.set_header("Allow", route->second + ", OPTIONS");
    } else {
      sendError(res, 405, req.method + " is not allowed on " + req.path + "; use " + route->second);
      res.set_header("Allow", route->second + ", OPTIONS");
    }
  };
  const std::string any_api_path = "/api(/.*)?";
  http.Get(any_api_path, unknown);
  http.Post(any_api_path, unknown);
  http.Put(any_api_path, unknown);
  http.Patch(any_api_path, unknown);
  http.Delete(any_api_path, unknown);
  http.Options(any_api_path, unknown);
}

// Study mode (docs/study.md): the routes of study::StudyApi, answered only
// when the server has a study database, else 404 saying how to start one.
void Server::Impl::addStudyRoutes() {
  using Get = std::function<study::ApiReply(study::StudyApi&, const httplib::Request&)>;
  using Post = std::function<study::ApiReply(study::StudyApi&, const httplib::Request&, const nlohmann::json&)>;
  const auto get = [this](const std::string& pattern, Get call) {
    http.Get(pattern, [this, call](const httplib::Request& req, httplib::Response& res) {
      guarded(req, res, [&] {
        const study::ApiReply reply = study ? call(*study, req) : study::StudyApi::disabled();
        send(res, jsonReply(reply.body, reply.status));
      });
    });
  };
  const auto post = [this](const std::string& pattern, Post call) {
    http.Post(pattern, [this, call](const httplib::Request& req, httplib::Response& res,
                                    const httplib::ContentReader& reader) {
      guarded(req, res, [&] {
        if (!study) {
          res.set_header("Connection", "close");  // the body is left unread
          return send(res, jsonReply(study::StudyApi::disabled().body, 404));
        }
        const nlohmann::json body = parseJsonBody(
            readBody(req, res, reader, options.limits.max_body_bytes, BodyKind::kJson),
            "a JSON object");
        const study::ApiReply reply = call(*study, req, body);
        send(res, jsonReply(reply.body, reply.status));
      });
    });
  };
  get("/api/study", [](study::StudyApi& api, const httplib::Request&) { return api.status(); });
  get("/api/study/plan",
      [](study::StudyApi& api, const httplib::Request& req) { return api.plan(req.get_param_value("participant")); });
  get(R"(/api/study/sessions/([^/]+))",
      [](study::StudyApi& api, const httplib::Request& req) { return api.session(req.matches[1].str()); });
  post("/api/study/sessions",
       [](study::StudyApi& api, const httplib::Request&, const nlohmann::json& body) { return api.createSession(body); });
  post(R"(/api/study/sessions/([^/]+)/events)",
       [](study::StudyApi& api, const httplib::Request& req, const nlohmann::json& body) {
         return api.appendEvents(req.matches[1].str(), body);
       });
  post(R"(/api/study/sessions/([^/]+)/finish)",
       [](study::StudyApi& api, const httplib::Request& req, const nlohmann::json& body) {
         return api.finish(req.matches[1].str(), body);
       });
}

void Server::Impl::addStaticFiles() {
  // httplib's mount serves GET and HEAD only, decodes %-escapes first and
  // refuses any path that climbs above the mount (tests/server check it).
  std::error_code error;
  if (!options.web_dir.empty() && fs::is_directory(options.web_dir, error)) {
    // Rebuilt front ends show up on reload: revalidate instead of caching.
    http.set_mount_point("/", options.web_dir, {{"Cache-Control", "no-cache"}});
  }
  for (const auto& [extension, type] : std::map<std::string, std::string>{{"js", "text/javascript"},
                                                                          {"mjs", "text/javascript"},
                                                                          {"wasm", "application/wasm"},
                                                                          {"map", "application/json"},
                                                                          {"glb", "model/gltf-binary"},
                                                                          {"webmanifest", "application/manifest+json"}}) {
    http.set_file_extension_and_mimetype_mapping(extension, type);
  }
  // Browsers ask for it on every page; without one in the web dir, "no
  // icon" instead of a 404 in the console.
  http.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  // Reached only when the mount has no index.html to answer / with.
  http.Get("/", [](const httplib::Request&, httplib::Response& res) {
    res.set_content(kFrontEndMissingPage, "text/html; charset=utf-8");
  });
}

void Server::Impl::addErrorHandling() {
  http.set_exception_handler([](const httplib::Request& req, httplib::Response& res, std::exception_ptr error) {
    sendException(req, res, error);
  });
  // Called for every status >= 400, also the ones an endpoint answered with
  // a message already; fills in a JSON error where httplib refused a request
  // itself (no route or file, body over the limit, malformed request).
  http.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    std::string message;
    switch (res.status) {
      case 404:
        message = "not found: " + req.path + " (the app is at /, the API under /api: " + routeList() + ")";
        break;
      case 413:
        message = "the request body is larger than the limit of " + std::to_string(options.limits.max_body_bytes) +
                  " bytes; send a smaller sketch";
        break;
      case 414:
        message = "the request URI is too long";
        break;
      case 400:
        message = "malformed HTTP request";
        break;
      default:
        message = "request refused (HTTP " + std::to_string(res.status) + ")";
    }
    sendError(res, res.status, message);
  });
  http.set_logger([this](const httplib::Request& req, const httplib::Response& res) {
    if (options.log_requests || res.status >= 500) {
      std::cerr << req.method << " " << req.path << " " << res.status << " " << res.body.size() << " bytes"
                << std::endl;
    }
  });
  http.set_default_headers({{"X-Content-Type-Options", "nosniff"}});
  // No response compression. Debian's httplib compresses every text and
  // JSON answer with brotli at quality 11 when the browser accepts it: about
  // 100 ms on each /api/interpret answer (whose budget is 25 ms) and seconds
  // for the app's script, to save bandwidth a local server does not need.
  // httplib decides from the request's Accept-Encoding and offers no switch;
  // the Request it hands out as const is its own non-const local, so the
  // header can be dropped here, before anything is answered.
  http.set_pre_routing_handler([](const httplib::Request& req, httplib::Response&) {
    const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
    return httplib::Server::HandlerResponse::Unhandled;
  });
}

Server::Server(const ServerOptions& options)
    : Server(options, [&] {
        std::string why;
        if (!options.isValid(&why)) throw InputError("server options: " + why);
        if (options.model_path.empty()) throw InputError("server options: model_path is empty; give the model file");
        // One torch thread per interpretation: concurrency comes from the workers.
        return std::make_shared<interpret::Interpreter>(options.model_path, 1);
      }()) {}

Server::Server(const ServerOptions& options, std::shared_ptr<interpret::Interpreter> interpreter) {
  std::string why;
  if (!options.isValid(&why)) throw InputError("server options: " + why);
  if (!interpreter) throw InputError("server: no interpreter given");
  impl_ = std::make_unique<Impl>(options, std::move(interpreter));
  Impl& s = *impl_;
  if (!options.study_db.empty()) {
    s.study = std::make_unique<study::StudyApi>(std::make_shared<study::StudyStore>(options.study_db));
  }
  const int workers = options.worker_threads;
  s.http.new_task_queue = [workers] { return new httplib::ThreadPool(static_cast<std::size_t>(workers)); };
  s.http.set_keep_alive_timeout(options.keep_alive_timeout_s);
  // httplib's default of 5 requests per keep-alive connection stays: at 100,
  // throughput under 8 to 64 clients rose by a third but p99 latency grew
  // to 5-12 s, as the workers kept serving the clients they had
  // (docs/hardening.md).
  s.http.set_payload_max_length(options.limits.max_body_bytes);
  // httplib's default socket options add SO_REUSEPORT, with which a second
  // server binds a port already in use without an error; keep SO_REUSEADDR
  // only (a restart right after a stop can still bind).
  s.http.set_socket_options([](socket_t sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  // httplib writes a response's headers and body in separate sends; with
  // Nagle's algorithm on, the body then waits for the client's delayed ACK:
  // 40 ms on every answer on Linux loopback (docs/hardening.md).
  s.http.set_tcp_nodelay(true);
  s.addRoutes();
  s.addStaticFiles();
  s.addErrorHandling();
}

Server::~Server() { stop(); }

void Server::start() {
  std::lock_guard<std::mutex> lock(impl_->lifecycle);
  Impl& s = *impl_;
  if (s.started) throw InputError("server: start() was already called (a Server starts once)");
  const std::string address = s.options.host + ":" + std::to_string(s.options.port);
  errno = 0;
  int port = -1;
  if (s.options.port == 0) {
    port = s.http.bind_to_any_port(s.options.host);
  } else if (s.http.bind_to_port(s.options.host, s.options.port)) {
    port = s.options.port;
  }
  if (port <= 0) throw InputError("cannot listen on " + address + ": " + reasonForBindFailure(errno));
  s.port = port;
  s.started = true;
  s.listener = std::thread([&s] { s.http.listen_after_bind(); });
  // stop() only acts once httplib reports running, so wait for that here.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!s.http.is_running()) {
    if (std::chrono::steady_clock::now() > deadline) {
      throw InputError("server on " + address + " did not start accepting connections within 10 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

void Server::stop() {
  std::lock_guard<std::mutex> lock(impl_->lifecycle);
  Impl& s = *impl_;
  if (!s.listener.joinable()) return;
  // Closes the listening socket; the listener then lets the workers finish
  // what they hold (requests in progress, queued connections) and joins them.
  s.http.stop();
  s.listener.join();
}

bool Server::running() const { return impl_->http.is_running(); }

int Server::port() const { return impl_->port; }

std::string Server::url() const {
  const std::string& host = impl_->options.host;
  const bool ipv6 = host.find(':') != std::string::npos;
  return "http://" + (ipv6 ? "[" + host + "]" : host) + ":" + std::to_string(impl_->port) + "/";
}

const ServerOptions& Server::options() const { return impl_->options; }

}  // namespace mannequin::server

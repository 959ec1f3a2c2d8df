// The HTTP server of the web app: the built front end as static files and a
// small JSON API over the library (docs/api.md has every route, example and
// status code).
//
//   POST /api/interpret        sketch JSON in, pose JSON out (interpret::resultToJson)
//   POST /api/export?format=   pose JSON in; a GLB, BVH or pose JSON file out
//   GET  /api/health           {"status": "ok", "model": ..., "version": ...}
//   /api/study/...             study mode, with ServerOptions::study_db (docs/study.md)
//   GET  /, /<file>            files of ServerOptions::web_dir (index.html at /)
//
// Built on cpp-httplib (Debian's libcpp-httplib-dev): connections are served
// by a pool of worker threads, and every interpretation uses the one
// Interpreter loaded at construction (the model is loaded once). Bad input
// answers 4xx with {"error": "..."} saying what is wrong and what to do;
// nothing a request sends can stop the server (an unexpected exception
// answers 500 with JSON and the server carries on).
//
// In a test, run it in-process on an ephemeral port:
//
//   server::ServerOptions options;
//   options.port = 0;
//   options.model_path = "models/interpreter.pt";
//   server::Server server(options);  // loads the model; throws InputError
//   server.start();                   // binds and serves in the background
//   httplib::Client client("127.0.0.1", server.port());
//   ...
//   server.stop();                    // in-flight requests finish first
//
// `mannequin serve` (apps/cli/serve.cpp) does the same until SIGINT/SIGTERM,
// with StopSignal below.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace mannequin::interpret {
class Interpreter;
}

namespace mannequin::server {

// What one request may carry; checked before anything is interpreted.
struct ServerLimits {
  std::size_t max_body_bytes = 8u << 20;  // request body, bytes (413 above)
  int max_strokes = 2000;                 // strokes per sketch (413 above)
  int max_points = 100000;                // points summed over all strokes (413 above)

  bool isValid(std::string* why = nullptr) const;
};

// At least 4: each open (keep-alive) browser connection holds a worker while
// it is open, so fewer workers than a page's parallel downloads would make
// API calls queue behind idle connections. More on machines with more cores.
int defaultWorkerThreads();
// The number of hardware threads (at least 1).
int defaultConcurrentInterpretations();

struct ServerOptions {
  std::string host = "127.0.0.1";  // address to listen on ("0.0.0.0": every interface)
  int port = 8080;                 // 0: an ephemeral port, read it from Server::port()
  std::string model_path;          // the interpreter model (.pt); required
  // The built front end (index.html + assets). Missing or without
  // index.html: the API still works and / answers a page saying how to
  // build the front end.
  std::string web_dir;
  int worker_threads = defaultWorkerThreads();  // connections served at once
  // Interpretations run at once on the shared Interpreter, traces of
  // uploaded scans counted with them (the rest wait their turn). Both are
  // CPU-bound, so more than the cores only adds latency to each.
  int max_concurrent_interpretations = defaultConcurrentInterpretations();
  // Seconds an idle keep-alive connection stays open. Short, because a
  // connection holds a worker while open, and stop() waits for it.
  int keep_alive_timeout_s = 1;
  ServerLimits limits;
  bool log_requests = false;  // one line per request on stderr (5xx are always logged)
  // Study mode: the SQLite file the study sessions are recorded in (created
  // if missing; study/study_store.h). Empty: the /api/study routes answer
  // 404 saying how to turn study mode on.
  std::string study_db;

  bool isValid(std::string* why = nullptr) const;
};

class Server {
 public:
  // Loads the model from options.model_path. Throws InputError if the
  // options are invalid or the model cannot be loaded.
  explicit Server(const ServerOptions& options);
  // Shares an already loaded interpreter (options.model_path is then only
  // reported by /api/health). Throws InputError if the options are invalid.
  Server(const ServerOptions& options, std::shared_ptr<interpret::Interpreter> interpreter);
  ~Server();  // stops if running
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds host:port and serves on background threads; returns once
  // connections are being accepted. Throws InputError if the address cannot
  // be bound (port in use, unknown host) or the server is already running.
  void start();
  // Stops accepting connections, lets requests in progress finish, then
  // returns (after at most about keep_alive_timeout_s more when a client
  // holds an idle connection). Safe to call more than once.
  void stop();
  bool running() const;

  int port() const;         // the bound port once started (the real one for port 0)
  std::string url() const;  // "http://HOST:PORT/"
  const ServerOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Catches SIGINT and SIGTERM from construction on, so a Ctrl+C while the
// model loads is not lost; wait() blocks until one arrives. The handler only
// writes to a pipe (async-signal-safe); the waiting thread then calls
// Server::stop(). The previous handlers are back once wait() returns (and
// on destruction), so a second Ctrl+C during a slow shutdown ends the
// process as usual.
class StopSignal {
 public:
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  int wait();  // the signal number that arrived (SIGINT or SIGTERM)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mannequin::server

// mannequin serve [--host 127.0.0.1] [--port 8080] [--model FILE] [--web DIR] [--threads N] [--study-db FILE]
#include <cstdio>
#include <filesystem>

#include "command.h"
#include "mannequin/server/server.h"

namespace mannequin::cli {
namespace {

class ServeCommand : public Command {
 public:
  CLI::App* add(CLI::App& parent) override {
    CLI::App* sub = parent.add_subcommand("serve", "Serve the web app and its HTTP API (docs/api.md) until Ctrl+C");
    sub->add_option("--host", options_.host, "Address to listen on (0.0.0.0: every interface)")->capture_default_str();
    sub->add_option("--port", options_.port, "Port (0: any free port; the line printed says which)")
        ->capture_default_str();
    sub->add_option("--model", options_.model_path, "Interpreter model")->capture_default_str();
    sub->add_option("--web", options_.web_dir, "The built front end (index.html and assets)")->capture_default_str();
    sub->add_option("--threads", options_.worker_threads, "Worker threads serving connections")
        ->capture_default_str();
    sub->add_option("--max-concurrent", options_.max_concurrent_interpretations,
                    "Interpretations (and traces of scans) run at once (the rest wait)")
        ->capture_default_str();
    sub->add_flag("--log", options_.log_requests, "Print one line per request on stderr");
    sub->add_option("--study-db", options_.study_db,
                    "Study mode: record study sessions in this SQLite file, created if missing (docs/study.md)");
    return sub;
  }

  int run() override {
    // Before the model loads, so a Ctrl+C meanwhile still stops cleanly.
    server::StopSignal stop_signal;
    server::Server server(options_);
    server.start();
    // The one line on stdout: scripts and the browser tests wait for it.
    std::printf("Listening on %s\n", server.url().c_str());
    std::fflush(stdout);
    if (!std::filesystem::exists(std::filesystem::path(options_.web_dir) / "index.html")) {
      std::fprintf(stderr,
                   "note: no front end in %s (build it with `make build`); the API works, / says how to build it\n",
                   options_.web_dir.c_str());
    }
    if (!options_.study_db.empty()) {
      std::fprintf(stderr, "study mode: recording sessions in %s\n", options_.study_db.c_str());
    }
    std::fprintf(stderr, "Open %s in a browser; Ctrl+C stops the server.\n", server.url().c_str());
    const int signal_number = stop_signal.wait();
    std::fprintf(stderr, "stopping (signal %d): finishing requests in progress\n", signal_number);
    server.stop();
    return 0;
  }

 private:
  server::ServerOptions options_ = [] {
    server::ServerOptions o;
    o.model_path = MANNEQUIN_DEFAULT_MODEL;
    o.web_dir = MANNEQUIN_DEFAULT_WEB_DIR;
    return o;
  }();
};

MANNEQUIN_REGISTER_COMMAND(ServeCommand, 80)

}  // namespace
}  // namespace mannequin::cli

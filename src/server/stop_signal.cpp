// SIGINT/SIGTERM to a pipe (the self-pipe trick): the handler does nothing
// but write(2), which is async-signal-safe; the thread in wait() reads it.
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>

#include "mannequin/core/error.h"
#include "mannequin/server/server.h"

namespace mannequin::server {

namespace {

int g_signal_pipe_write = -1;  // one StopSignal at a time

extern "C" void writeSignalToPipe(int signal_number) {
  const int saved_errno = errno;
  const unsigned char byte = static_cast<unsigned char>(signal_number);
  [[maybe_unused]] const ssize_t written = ::write(g_signal_pipe_write, &byte, 1);
  errno = saved_errno;
}

}  // namespace

struct StopSignal::Impl {
  int pipe_fds[2] = {-1, -1};
  struct sigaction previous_int {};
  struct sigaction previous_term {};
  bool handlers_installed = false;

  void restoreHandlers() {
    if (!handlers_installed) return;
    ::sigaction(SIGINT, &previous_int, nullptr);
    ::sigaction(SIGTERM, &previous_term, nullptr);
    handlers_installed = false;
  }
};

StopSignal::StopSignal() : impl_(std::make_unique<Impl>()) {
  if (g_signal_pipe_write != -1) throw InputError("StopSignal: only one may exist at a time");
  if (::pipe2(impl_->pipe_fds, O_CLOEXEC) != 0) {
    throw InputError(std::string("StopSignal: cannot create a pipe: ") + std::strerror(errno));
  }
  // A full pipe must not block the handler: a second signal is then dropped.
  ::fcntl(impl_->pipe_fds[1], F_SETFL, O_NONBLOCK);
  g_signal_pipe_write = impl_->pipe_fds[1];
  struct sigaction action {};
  action.sa_handler = writeSignalToPipe;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  ::sigaction(SIGINT, &action, &impl_->previous_int);
  ::sigaction(SIGTERM, &action, &impl_->previous_term);
  impl_->handlers_installed = true;
}

StopSignal::~StopSignal() {
  impl_->restoreHandlers();
  g_signal_pipe_write = -1;
  ::close(impl_->pipe_fds[0]);
  ::close(impl_->pipe_fds[1]);
}

int StopSignal::wait() {
  unsigned char byte = 0;
  for (;;) {
    const ssize_t n = ::read(impl_->pipe_fds[0], &byte, 1);
    if (n == 1) break;
    if (n < 0 && errno == EINTR) continue;
    throw InputError(std::string("StopSignal: cannot read the signal pipe: ") + std::strerror(errno));
  }
  impl_->restoreHandlers();
  return byte;
}

}  // namespace mannequin::server

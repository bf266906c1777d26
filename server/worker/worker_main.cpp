// veritas-worker: runs simulations for veritas-server, one at a time, in its own process (ODE's
// collision code is not thread-safe, and a crash or a runaway run must not take the server down).
// Requests on stdin, replies on stdout, one JSON line each (protocol.hpp, docs/workers.md); logs go
// to stderr. SIGUSR1 ends the current run at its next step boundary; SIGTERM too, then exits.
#include "protocol.hpp"
#include "run_executor.hpp"

#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <string_view>

namespace {

namespace proto = veritas::worker_protocol;

// Written by the signal handlers, read at step boundaries.
volatile std::sig_atomic_t g_stop_ordinal = 0;  // sigqueue()d: stop the request with this ordinal
volatile std::sig_atomic_t g_stop_any = 0;      // plain kill(): stop whatever runs
volatile std::sig_atomic_t g_terminate = 0;
int g_current_ordinal = 0;

void on_stop(int, siginfo_t* info, void*) {
  if (info != nullptr && info->si_code == SI_QUEUE) g_stop_ordinal = info->si_value.sival_int;
  else g_stop_any = 1;
}
void on_terminate(int) { g_terminate = 1; }

bool stop_requested() { return g_terminate != 0 || g_stop_any != 0 || (g_current_ordinal != 0 && g_stop_ordinal == g_current_ordinal); }

void install_handlers() {
  struct sigaction stop {};
  stop.sa_sigaction = on_stop;
  stop.sa_flags = SA_SIGINFO;  // no SA_RESTART: a blocking read returns EINTR and we look at the flags
  sigemptyset(&stop.sa_mask);
  sigaction(proto::kStopSignal, &stop, nullptr);
  struct sigaction term {};
  term.sa_handler = on_terminate;
  sigemptyset(&term.sa_mask);
  sigaction(SIGTERM, &term, nullptr);
  sigaction(SIGINT, &term, nullptr);
}

/// Reads one line from fd 0 (without the newline); false at EOF or on SIGTERM.
bool read_line(std::string& buffer, std::string& line) {
  for (;;) {
    if (const std::size_t nl = buffer.find('\n'); nl != std::string::npos) {
      line.assign(buffer, 0, nl);
      buffer.erase(0, nl + 1);
      return true;
    }
    if (g_terminate) return false;
    char chunk[65536];
    const ssize_t n = ::read(0, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    buffer.append(chunk, static_cast<std::size_t>(n));
  }
}

}  // namespace

int main(int argc, char** argv) {
  veritas::worker::ExecutorOptions options;
  for (int i = 1; i < argc; ++i) {
    if (std::string_view(argv[i]) == proto::kTestHooksFlag) {
      options.test_hooks = true;
    } else {
      std::fprintf(stderr, "usage: veritas-worker [%s]\n  (started by veritas-server; reads run requests on stdin)\n", proto::kTestHooksFlag.data());
      return 2;
    }
  }
  // Replies must reach the pool even when the server was started with SIGPIPE ignored: a write
  // to a vanished server fails with EPIPE and LineWriter exits.
  install_handlers();

  veritas::worker::LineWriter out(1);
  veritas::worker::RunExecutor executor(options, out, stop_requested);
  std::string ready = R"({"type":"ready","pid":)" + std::to_string(::getpid()) + "}";
  out.write_line(ready);

  std::string buffer, request;
  while (read_line(buffer, request)) {
    ++g_current_ordinal;  // the pool counts the lines it writes the same way
    g_stop_any = 0;
    try {
      executor.execute(request);
    } catch (const std::bad_alloc&) {
      // Everything the run held is unwound and freed by now; still, no allocation here.
      char line[256];
      const int n = std::snprintf(line, sizeof line, R"({"type":"error","run":%d,"message":"%s"})" "\n", executor.current_run(), proto::kMemoryExceededMessage.data());
      out.write_raw(line, static_cast<std::size_t>(n));
      std::fprintf(stderr, "veritas-worker: out of memory in a run: exiting\n");
      std::_Exit(proto::kExitMemoryExceeded);
    }
    if (g_terminate) break;
  }
  return 0;
}

#include "worker_pool.hpp"

#include "worker/protocol.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <system_error>

// AddressSanitizer reserves terabytes of address space for its shadow memory at start: under
// RLIMIT_AS (or RLIMIT_DATA, which counts the same private writable mappings) an ASan-built
// worker cannot even start. Sanitizer builds run their workers unbounded.
#if defined(__SANITIZE_ADDRESS__)
#define VERITAS_WORKER_POOL_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VERITAS_WORKER_POOL_ASAN 1
#endif
#endif
#ifndef VERITAS_WORKER_POOL_ASAN
#define VERITAS_WORKER_POOL_ASAN 0
#endif

namespace veritas::server {

namespace proto = worker_protocol;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::chrono::seconds kShutdownGrace{5};
constexpr std::size_t kReadChunk = 64 * 1024;
constexpr int kReadsPerWakeup = 16;  // then the other workers get their turn

std::string signal_description(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  return "worker killed by signal " + std::to_string(sig) + (abbrev ? " (SIG" + std::string(abbrev) + ")" : std::string());
}

/// The pipe ends the child dup2()s onto 0 and 1 must not be 0, 1 or 2 themselves.
int above_stdio(int fd) {
  if (fd > 2) return fd;
  const int moved = fcntl(fd, F_DUPFD_CLOEXEC, 3);
  close(fd);
  return moved;
}

void log(const std::string& text) { std::fprintf(stderr, "worker pool: %s\n", text.c_str()); }

}  // namespace

struct WorkerPool::Worker {
  enum class State { Down, Starting, Idle, Busy };
  State state = State::Down;
  pid_t pid = -1;
  int to_worker = -1;    // its stdin (non-blocking)
  int from_worker = -1;  // its stdout (non-blocking)
  std::string input;     // request bytes not written yet
  std::string output;    // bytes read, not yet a whole line
  std::size_t scanned = 0;  // output[0, scanned) holds no newline: a MB line is scanned once
  std::uint64_t requests = 0;  // lines written: the ordinal of the current request (protocol.hpp)
  std::string job_id;
  int run = 0;
  Clock::time_point run_started;
  bool time_killed = false, memory_error = false, shutdown_killed = false;
  int quick_deaths = 0;  // deaths before "ready" in a row: back off instead of fork-looping
  Clock::time_point respawn_at;
};

WorkerPool::WorkerPool(WorkerPoolOptions options, WorkerEvents events) : options_(std::move(options)), events_(std::move(events)) {
  argv_.push_back(options_.worker_executable);
  if (options_.test_hooks) argv_.emplace_back(proto::kTestHooksFlag);
}

WorkerPool::~WorkerPool() { shutdown(); }

void WorkerPool::start() {
  std::unique_lock lock(mutex_);
  if (started_) return;
  started_ = true;
  // A write to a worker that just died must fail with EPIPE, not kill the server.
  std::signal(SIGPIPE, SIG_IGN);
  int wake[2];
  if (pipe2(wake, O_CLOEXEC | O_NONBLOCK) != 0) throw std::system_error(errno, std::generic_category(), "worker pool: pipe2");
  wake_read_ = wake[0];
  wake_write_ = wake[1];
  if (VERITAS_WORKER_POOL_ASAN && options_.memory_limit_bytes > 0)
    log("built with AddressSanitizer: the workers' memory bound is not enforced (ASan needs its address space)");
  for (int i = 0; i < std::max(1, options_.workers); ++i) workers_.push_back(std::make_unique<Worker>());
  // Workers are forked by the supervisor thread: PR_SET_PDEATHSIG follows the forking thread.
  supervisor_ = std::thread([this] { supervise(); });
  all_done_.wait(lock, [this] { return spawned_; });
}

void WorkerPool::spawn(Worker& w) {
  int in[2], out[2];
  if (pipe2(in, O_CLOEXEC) != 0) {
    log(std::string("pipe2: ") + std::strerror(errno));
    w.respawn_at = Clock::now() + std::chrono::seconds(1);
    return;
  }
  if (pipe2(out, O_CLOEXEC) != 0) {
    log(std::string("pipe2: ") + std::strerror(errno));
    close(in[0]);
    close(in[1]);
    w.respawn_at = Clock::now() + std::chrono::seconds(1);
    return;
  }
  for (int* fd : {&in[0], &in[1], &out[0], &out[1]}) *fd = above_stdio(*fd);
  // Everything the child needs is ready before fork(): after it, only async-signal-safe calls.
  std::vector<char*> argv;
  for (std::string& a : argv_) argv.push_back(a.data());
  argv.push_back(nullptr);
  const bool bound = options_.memory_limit_bytes > 0 && !VERITAS_WORKER_POOL_ASAN;
  rlimit limit{};
  limit.rlim_cur = limit.rlim_max = static_cast<rlim_t>(options_.memory_limit_bytes);
  const pid_t parent = getpid();
  // Simulations are batch work: below the server's own threads (the API, the streams) and whatever
  // else the machine runs interactively, e.g. the dashboard's browser on a 2-core laptop. Under
  // contention a worker then yields; on an otherwise idle machine it runs as fast as before.
  // With autogroup scheduling (Linux's default on desktops and many servers) a nice value only
  // ranks processes of one session against each other, so each worker is a session of its own and
  // its autogroup gets the same nice value: then it yields to other sessions' work too.
  errno = 0;
  const int server_nice = getpriority(PRIO_PROCESS, 0);
  const int worker_nice = errno == 0 ? std::min(19, server_nice + std::max(0, options_.nice_increment)) : 19;
  const std::string autogroup_nice = std::to_string(worker_nice);  // formatted before fork()

  const pid_t pid = fork();
  if (pid == 0) {
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);  // the server's threads may block signals
    struct sigaction dfl {};
    dfl.sa_handler = SIG_DFL;
    sigaction(SIGPIPE, &dfl, nullptr);  // ignored dispositions survive exec
    prctl(PR_SET_PDEATHSIG, SIGKILL);   // the server gone: nobody wants the run
    setsid();  // a terminal's Ctrl-C goes to the server, which stops runs at step boundaries
    if (getppid() != parent) _exit(1);
    dup2(in[0], 0);
    dup2(out[1], 1);
    if (close_range(3, ~0U, 0) != 0)
      for (int fd = 3; fd < 65536; ++fd) close(fd);
    if (bound) setrlimit(RLIMIT_AS, &limit);
    if (options_.nice_increment > 0) {  // lowering needs no privilege
      setpriority(PRIO_PROCESS, 0, worker_nice);
      if (const int group = open("/proc/self/autogroup", O_WRONLY | O_CLOEXEC); group >= 0) {  // absent: no autogroups
        [[maybe_unused]] const ssize_t written = write(group, autogroup_nice.data(), autogroup_nice.size());
        close(group);
      }
    }
    execv(argv[0], argv.data());
    constexpr char kMessage[] = "worker pool: cannot execute the worker\n";
    [[maybe_unused]] const ssize_t ignored = write(2, kMessage, sizeof kMessage - 1);
    _exit(127);
  }
  close(in[0]);
  close(out[1]);
  if (pid < 0) {
    log(std::string("fork: ") + std::strerror(errno));
    close(in[1]);
    close(out[0]);
    w.respawn_at = Clock::now() + std::chrono::seconds(1);
    return;
  }
  fcntl(in[1], F_SETFL, O_NONBLOCK);
  fcntl(out[0], F_SETFL, O_NONBLOCK);
  w.state = Worker::State::Starting;
  w.pid = pid;
  w.to_worker = in[1];
  w.from_worker = out[0];
  w.input.clear();
  w.output.clear();
  w.scanned = 0;
  w.requests = 0;
  w.time_killed = w.memory_error = w.shutdown_killed = false;
}

void WorkerPool::wake() {
  const char byte = 1;
  [[maybe_unused]] const ssize_t ignored = write(wake_write_, &byte, 1);  // a full pipe wakes anyway
}

bool WorkerPool::submit(RunRequest request) {
  {
    std::lock_guard lock(mutex_);
    if (!started_ || stopping_) return false;
    const auto it = std::find_if(workers_.begin(), workers_.end(), [](const auto& w) { return w->state == Worker::State::Idle; });
    if (it == workers_.end()) return false;
    Worker& w = **it;
    w.state = Worker::State::Busy;
    w.job_id = std::move(request.job_id);
    w.run = request.run;
    w.run_started = Clock::now();
    w.time_killed = w.memory_error = false;
    ++w.requests;
    // One request, one line: the worker numbers requests by lines, as the stop signal does.
    // (A newline can only be whitespace between JSON tokens: a space says the same.)
    std::replace(request.request_line.begin(), request.request_line.end(), '\n', ' ');
    w.input += request.request_line;
    w.input += '\n';
    ++outstanding_;
    flush_input(w);
  }
  wake();  // the supervisor arms the run's time bound and writes what the pipe did not take
  return true;
}

void WorkerPool::flush_input(Worker& w) {
  while (!w.input.empty() && w.to_worker >= 0) {
    const ssize_t n = write(w.to_worker, w.input.data(), w.input.size());
    if (n > 0) {
      w.input.erase(0, static_cast<std::size_t>(n));
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else {
      if (n < 0 && errno != EAGAIN) w.input.clear();  // EPIPE: it died; its stdout's EOF tells the rest
      return;
    }
  }
}

int WorkerPool::idle_workers() const {
  std::lock_guard lock(mutex_);
  if (stopping_) return 0;
  return static_cast<int>(std::count_if(workers_.begin(), workers_.end(), [](const auto& w) { return w->state == Worker::State::Idle; }));
}

int WorkerPool::live_workers() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(std::count_if(workers_.begin(), workers_.end(), [](const auto& w) { return w->state != Worker::State::Down; }));
}

std::uint64_t WorkerPool::restarts() const {
  std::lock_guard lock(mutex_);
  return restarts_;
}

void WorkerPool::signal_stop(Worker& w) {
  sigval value{};
  value.sival_int = static_cast<int>(w.requests);  // only this request stops, not the next one
  if (w.pid > 0) sigqueue(w.pid, proto::kStopSignal, value);
}

void WorkerPool::stop_run(const std::string& job_id, int run) {
  std::lock_guard lock(mutex_);
  for (auto& w : workers_)
    if (w->state == Worker::State::Busy && w->job_id == job_id && w->run == run) signal_stop(*w);
}

void WorkerPool::stop_all() {
  std::lock_guard lock(mutex_);
  for (auto& w : workers_)
    if (w->state == Worker::State::Busy) signal_stop(*w);
}

bool WorkerPool::wait_idle(double timeout_s) {
  std::unique_lock lock(mutex_);
  return all_done_.wait_for(lock, std::chrono::duration<double>(timeout_s), [this] { return outstanding_ == 0; });
}

void WorkerPool::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (!started_) return;
    if (!stopping_) {
      stopping_ = true;
      kill_at_ = Clock::now() + kShutdownGrace;
      for (auto& w : workers_) {
        if (w->state == Worker::State::Busy) signal_stop(*w);
        // EOF on its stdin: a worker exits once its run is over (at once when idle).
        if (w->to_worker >= 0) close(w->to_worker);
        w->to_worker = -1;
        w->input.clear();
      }
    }
  }
  wake();
  if (supervisor_.joinable() && supervisor_.get_id() != std::this_thread::get_id()) supervisor_.join();
  std::lock_guard lock(mutex_);
  if (wake_read_ >= 0) close(wake_read_);
  if (wake_write_ >= 0) close(wake_write_);
  wake_read_ = wake_write_ = -1;
}

// ---- the supervisor thread ----------------------------------------------------------------------

void WorkerPool::finish_run(Worker& w, RunExit exit, Callbacks& out) {
  out.push_back([this, job = w.job_id, run = w.run, exit = std::move(exit)] {
    try {
      if (events_.on_exit) events_.on_exit(job, run, exit);
    } catch (const std::exception& e) {
      log(std::string("on_exit threw: ") + e.what());
    }
    std::lock_guard lock(mutex_);
    --outstanding_;
    all_done_.notify_all();
  });
}

void WorkerPool::handle_line(Worker& w, std::string line, Callbacks& out) {
  const std::string_view type = proto::message_type(line);
  if (type == proto::kTypeReady) {
    if (w.state == Worker::State::Starting) {
      w.state = Worker::State::Idle;
      w.quick_deaths = 0;
      if (events_.on_idle) out.push_back(events_.on_idle);
    }
    return;
  }
  if (w.state != Worker::State::Busy) {
    log("a line from a worker without a run, ignored: " + line.substr(0, 120));
    return;
  }
  // Route with the protocol's own constants: the view outlives the callback's line.
  for (const std::string_view forwarded : {proto::kTypeStep, proto::kTypeTask, proto::kTypeSeries, proto::kTypeFrame})
    if (type == forwarded) {
      if (events_.on_message)
        out.push_back([this, job = w.job_id, run = w.run, forwarded, line = std::move(line)] {
          try {
            events_.on_message(job, run, forwarded, line);
          } catch (const std::exception& e) {
            log(std::string("on_message threw: ") + e.what());
          }
        });
      return;
    }
  if (type == proto::kTypeDone) {
    // {"type":"done","run":K,"status":"cancelled"} is short; a finished one is megabytes: look at its head.
    const bool cancelled = std::string_view(line).substr(0, 80).find(R"("status":"cancelled")") != std::string_view::npos;
    RunExit exit{cancelled ? RunExit::Kind::Cancelled : RunExit::Kind::Done, std::move(line), cancelled ? "cancelled at a step boundary" : ""};
    finish_run(w, std::move(exit), out);
    w.state = Worker::State::Idle;
    if (events_.on_idle && !stopping_) out.push_back(events_.on_idle);
    return;
  }
  if (type == proto::kTypeError) {
    std::string message;
    try {
      message = nlohmann::json::parse(line).value("message", std::string());
    } catch (const std::exception&) {
      message = line;
    }
    if (message == proto::kMemoryExceededMessage) {
      w.memory_error = true;  // it exits next; the run ends when it is reaped
      return;
    }
    finish_run(w, RunExit{RunExit::Kind::Error, std::move(line), std::move(message)}, out);
    w.state = Worker::State::Idle;
    if (events_.on_idle && !stopping_) out.push_back(events_.on_idle);
    return;
  }
  log("an unknown line from the worker, ignored: " + line.substr(0, 120));
}

void WorkerPool::read_output(Worker& w, Callbacks& out) {
  char chunk[kReadChunk];
  bool eof = false;
  for (int i = 0; i < kReadsPerWakeup; ++i) {
    const ssize_t n = read(w.from_worker, chunk, sizeof chunk);
    if (n > 0) {
      w.output.append(chunk, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && errno == EAGAIN) break;
    eof = true;  // 0, or an error: either way nothing more comes
    break;
  }
  std::size_t begin = 0;
  for (std::size_t nl; (nl = w.output.find('\n', std::max(begin, w.scanned))) != std::string::npos; begin = nl + 1)
    handle_line(w, w.output.substr(begin, nl - begin), out);
  w.output.erase(0, begin);
  w.scanned = w.output.size();
  if (eof) reap(w, out);
}

void WorkerPool::reap(Worker& w, Callbacks& out) {
  if (w.from_worker >= 0) close(w.from_worker);
  if (w.to_worker >= 0) close(w.to_worker);
  w.from_worker = w.to_worker = -1;
  int status = 0;
  // Its stdout closes only when it exits: this wait is short.
  while (waitpid(w.pid, &status, 0) < 0 && errno == EINTR) {
  }
  const bool was_busy = w.state == Worker::State::Busy;
  const bool was_starting = w.state == Worker::State::Starting;
  w.state = Worker::State::Down;
  w.pid = -1;
  w.output.clear();
  w.scanned = 0;
  w.input.clear();

  std::string how = WIFSIGNALED(status) ? signal_description(WTERMSIG(status)) : "worker exited with status " + std::to_string(WEXITSTATUS(status));
  if (was_busy) {
    RunExit exit;
    const bool memory = w.memory_error || (WIFEXITED(status) && WEXITSTATUS(status) == proto::kExitMemoryExceeded);
    if (memory) {
      exit.kind = RunExit::Kind::MemoryExceeded;
      exit.reason = "memory bound of " + std::to_string(options_.memory_limit_bytes >> 20) + " MiB exceeded";
    } else if (w.time_killed) {
      char text[96];
      std::snprintf(text, sizeof text, "time bound of %g s exceeded", options_.run_wall_limit_s);
      exit.kind = RunExit::Kind::TimeExceeded;
      exit.reason = text;
    } else if (w.shutdown_killed) {
      exit.kind = RunExit::Kind::Crashed;
      exit.reason = "worker killed at shutdown: the run reached no step boundary within 5 s";
    } else {
      exit.kind = RunExit::Kind::Crashed;
      exit.reason = how;
    }
    log("run " + std::to_string(w.run) + " of job " + w.job_id + " ended: " + exit.reason);
    finish_run(w, std::move(exit), out);
  }
  if (stopping_) return;
  ++restarts_;
  if (was_starting) {
    // Died before it could say "ready" (bad executable, no memory): retry, more slowly each time.
    w.quick_deaths = std::min(w.quick_deaths + 1, 6);
    w.respawn_at = Clock::now() + std::chrono::milliseconds(100 << w.quick_deaths);
    log(how + " before it was ready; restarting it soon");
  } else {
    w.respawn_at = Clock::now();
    if (!was_busy) log(how + " while idle; restarting it");
  }
}

void WorkerPool::supervise() {
  std::unique_lock lock(mutex_);
  for (auto& w : workers_) spawn(*w);
  spawned_ = true;
  all_done_.notify_all();

  std::vector<pollfd> fds;
  std::vector<Worker*> owner;
  for (;;) {
    const Clock::time_point now = Clock::now();
    Clock::time_point next = Clock::time_point::max();
    bool any_alive = false;
    for (auto& wp : workers_) {
      Worker& w = *wp;
      if (w.state == Worker::State::Busy && options_.run_wall_limit_s > 0 && !w.time_killed) {
        const auto limit = w.run_started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.run_wall_limit_s));
        if (now >= limit) {
          kill(w.pid, SIGKILL);  // a runaway run: no step boundary to wait for
          w.time_killed = true;
        } else {
          next = std::min(next, limit);
        }
      }
      if (stopping_ && w.state != Worker::State::Down && !w.shutdown_killed) {
        if (now >= kill_at_) {
          kill(w.pid, SIGKILL);
          w.shutdown_killed = true;
        } else {
          next = std::min(next, kill_at_);
        }
      }
      if (w.state == Worker::State::Down && !stopping_) {
        if (now >= w.respawn_at) spawn(w);
        else next = std::min(next, w.respawn_at);
      }
      any_alive = any_alive || w.state != Worker::State::Down;
    }
    if (stopping_ && !any_alive) break;

    fds.assign(1, pollfd{wake_read_, POLLIN, 0});
    owner.assign(1, nullptr);
    for (auto& wp : workers_) {
      if (wp->from_worker >= 0) {
        fds.push_back({wp->from_worker, POLLIN, 0});
        owner.push_back(wp.get());
      }
      if (wp->to_worker >= 0 && !wp->input.empty()) {
        fds.push_back({wp->to_worker, POLLOUT, 0});
        owner.push_back(wp.get());
      }
    }
    int timeout_ms = -1;
    if (next != Clock::time_point::max())
      timeout_ms = static_cast<int>(std::clamp<long long>(std::chrono::duration_cast<std::chrono::milliseconds>(next - now).count() + 1, 0, 60'000));
    lock.unlock();
    const int ready = poll(fds.data(), fds.size(), timeout_ms);
    lock.lock();
    if (ready < 0 && errno != EINTR) {
      log(std::string("poll: ") + std::strerror(errno));
      continue;
    }

    Callbacks callbacks;
    if (fds[0].revents != 0) {
      char drain[256];
      while (read(wake_read_, drain, sizeof drain) > 0) {
      }
    }
    for (std::size_t i = 1; i < fds.size(); ++i) {
      if (fds[i].revents == 0) continue;
      Worker& w = *owner[i];
      if (fds[i].events == POLLIN && fds[i].fd == w.from_worker) read_output(w, callbacks);  // HUP reads as EOF
      else if (fds[i].events == POLLOUT && fds[i].fd == w.to_worker) {
        if (fds[i].revents & (POLLERR | POLLHUP)) w.input.clear();  // died: its stdout tells
        else flush_input(w);
      }
    }
    if (!callbacks.empty()) {
      lock.unlock();
      for (auto& callback : callbacks) callback();
      lock.lock();
    }
  }
}

}  // namespace veritas::server

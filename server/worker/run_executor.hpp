#pragma once
// Runs one request of the worker protocol (protocol.hpp): builds the study from the job spec,
// steps the run's Simulation to its end and writes the run's step, task, series and done lines
// (or one error line). The process around it (signals, stdin) is worker_main.cpp's.
#include "veritas/sim/study.hpp"

namespace veritas::sim {
class EyeRenderer;
}

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace veritas::worker {

/// Where reply lines go: one write per line, newline added, nothing buffered (the pool sees a
/// step as soon as it is made).
class LineWriter {
 public:
  explicit LineWriter(int fd) : fd_(fd) {}
  void write_line(std::string& line);  ///< appends '\n' (and takes it off again)
  /// For the memory-exhausted path: no allocation.
  void write_raw(const char* data, std::size_t size);

 private:
  int fd_;
};

struct ExecutorOptions {
  bool test_hooks = false;
};

enum class RunEnd { Finished, Cancelled, Error };

class RunExecutor {
 public:
  /// `stop_requested` is asked at every step boundary (it reads the signal flags).
  RunExecutor(ExecutorOptions options, LineWriter& out, std::function<bool()> stop_requested);
  ~RunExecutor();

  /// One request line. A std::bad_alloc is not caught here: worker_main reports it and exits.
  RunEnd execute(const std::string& request_line);
  /// The "run" of the request being executed (-1 before it is known).
  int current_run() const { return current_run_; }

 private:
  struct CachedStudy;
  RunEnd run(const nlohmann::json& request, int run);
  void error(int run, std::string_view message);
  const sim::StudySpec& study_for(const nlohmann::json& request);

  ExecutorOptions options_;
  LineWriter& out_;
  std::function<bool()> stop_requested_;
  std::unique_ptr<CachedStudy> cache_;
  std::unique_ptr<sim::EyeRenderer> renderer_;  // one GL context per worker, made at its first frame
  int current_run_ = -1;  // the last job's study: its next run skips validation
};

/// Appends `value` with at most `decimals` decimals and no trailing zeros ("0.5", "-1.25", "0");
/// "null" when not finite. The step message's numbers: compact and fast.
void append_number(std::string& out, double value, int decimals);

/// RFC 4648 base64 (the "series" data is binary).
std::string base64_encode(std::string_view bytes);

}  // namespace veritas::worker

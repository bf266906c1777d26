// The SQLite store under a worker's write load (bench/README-store.md): frames (320x240 PNG-sized
// blobs) one call per frame from several threads or ten per call, stream events, and the
// claim -> finish cycle of a run. Each benchmark runs on a fresh database in a temporary directory
// with the production settings (WAL, synchronous=FULL), so commits include their fsync.
#include <benchmark/benchmark.h>
#include <stdlib.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "sqlite_store.hpp"
#include "veritas/storage/store.hpp"

namespace {

namespace fs = std::filesystem;
using veritas::storage::FrameRecord;
using veritas::storage::SqliteStore;

constexpr std::size_t kPngBytes = 60 * 1024;  // a 320x240 eye view compresses to about this

/// A fresh store in its own directory, removed at the end.
class BenchStore {
 public:
  BenchStore() {
    std::string pattern = (fs::temp_directory_path() / "veritas-bench-store-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = pattern;
    veritas::storage::SqliteOptions options;
    options.path = (dir_ / "veritas.db").string();
    store_ = std::make_unique<SqliteStore>(options);
  }
  BenchStore(const BenchStore&) = delete;
  BenchStore& operator=(const BenchStore&) = delete;
  ~BenchStore() {
    store_.reset();
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  SqliteStore& operator*() { return *store_; }
  SqliteStore* operator->() { return store_.get(); }

 private:
  fs::path dir_;
  std::unique_ptr<SqliteStore> store_;
};

/// Deterministic incompressible bytes, like a PNG's deflate stream.
std::string png_like_bytes(std::uint32_t seed) {
  std::mt19937 random(seed);
  std::string bytes(kPngBytes, '\0');
  for (char& byte : bytes) byte = static_cast<char>(random() & 0xFFU);
  return bytes;
}

veritas::storage::NewJob bench_job(const std::string& id, int runs) {
  veritas::storage::NewJob job;
  job.id = id;
  job.tenant_id = "bench";
  job.name = id;
  job.spec_json = std::string(4096, ' ');  // a realistic spec size
  for (int run = 0; run < runs; ++run) job.runs.push_back({run, 0, run, "fully-capable"});
  return job;
}

/// Frames as workers store them: state.range(0) threads, state.range(1) frames per put_frames call.
void BM_PutFrames(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const int per_call = static_cast<int>(state.range(1));
  constexpr int kCallsPerThread = 10;
  BenchStore store;
  store->create_job(bench_job("job", threads), 0);
  const std::string png = png_like_bytes(42);

  std::int64_t frames = 0;
  std::int64_t next_id = 0;
  const std::int64_t transactions_before = store->write_transactions();
  for (auto _ : state) {
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t) {
      const std::int64_t first_id = next_id + static_cast<std::int64_t>(t) * kCallsPerThread * per_call;
      workers.emplace_back([&store, &png, t, per_call, first_id] {
        std::int64_t id = first_id;
        for (int call = 0; call < kCallsPerThread; ++call) {
          std::vector<FrameRecord> batch;
          for (int i = 0; i < per_call; ++i, ++id) {
            std::string frame_id = "f";  // (not "f" + to_string: GCC 12's false -Wrestrict)
            frame_id += std::to_string(id);
            batch.push_back({std::move(frame_id), "job", t, 0.04 * static_cast<double>(id),
                             (id % 2 == 0) ? "left" : "right", true, 320, 240, png});
          }
          store->put_frames(batch);
        }
      });
    }
    for (auto& worker : workers) worker.join();
    const std::int64_t stored = static_cast<std::int64_t>(threads) * kCallsPerThread * per_call;
    next_id += stored;
    frames += stored;
  }
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(frames), benchmark::Counter::kIsRate);
  state.counters["MB_per_s"] = benchmark::Counter(static_cast<double>(frames) * kPngBytes / 1e6,
                                                  benchmark::Counter::kIsRate);
  state.counters["frames_per_commit"] =
      static_cast<double>(frames) / static_cast<double>(std::max<std::int64_t>(1, store->write_transactions() - transactions_before));
}
BENCHMARK(BM_PutFrames)->Args({1, 1})->Args({2, 1})->Args({4, 1})->Args({1, 10})->Args({2, 10})
    ->ArgNames({"threads", "per_call"})->UseRealTime()->Unit(benchmark::kMillisecond);

/// Stream events (task messages, ~200 bytes) appended one per call from state.range(0) threads.
void BM_AppendEvents(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  constexpr int kPerThread = 50;
  BenchStore store;
  store->create_job(bench_job("job", threads), 0);
  const std::string json(200, 'e');
  std::int64_t events = 0;
  for (auto _ : state) {
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t) {
      workers.emplace_back([&store, &json, t] {
        for (int i = 0; i < kPerThread; ++i) store->append_events({{0, "job", t, "task", json}});
      });
    }
    for (auto& worker : workers) worker.join();
    events += static_cast<std::int64_t>(threads) * kPerThread;
  }
  state.counters["events_per_s"] = benchmark::Counter(static_cast<double>(events), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_AppendEvents)->Arg(1)->Arg(8)->ArgName("threads")->UseRealTime()->Unit(benchmark::kMillisecond);

/// One run's lifecycle on the queue: claim under a lease, finish with its result (three commits
/// with create_job, which is outside the timing).
void BM_ClaimAndFinishRun(benchmark::State& state) {
  BenchStore store;
  const std::string result(2048, 'r');
  std::int64_t job_number = 0;
  std::int64_t runs = 0;
  for (auto _ : state) {
    state.PauseTiming();
    const std::string id = "job" + std::to_string(job_number++);
    store->create_job(bench_job(id, 1), 0);
    state.ResumeTiming();

    const auto claim = store->claim_run("worker", 0, 30'000);
    if (!claim) {
      state.SkipWithError("nothing to claim");
      break;
    }
    veritas::storage::RunOutcome outcome;
    outcome.job_id = claim->job_id;
    outcome.run = claim->run;
    outcome.outcome = "success";
    outcome.result_json = result;
    outcome.document_json = result;
    outcome.run_finished_event_json = "{}";
    benchmark::DoNotOptimize(store->finish_run("worker", outcome));
    ++runs;
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ClaimAndFinishRun)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();

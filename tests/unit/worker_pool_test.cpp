// The WorkerPool with the real veritas-worker (docs/workers.md): a run streams its steps, task
// events and motion series and ends with the same result as veritas-sim; a crash, a memory bound,
// a time bound, a stop and a bad job each end only their own run; shutdown does not wait for runs.
#include "worker_pool.hpp"

#include "veritas/api/job_document.hpp"
#include "veritas/api/motion_series.hpp"
#include "veritas/api/results_document.hpp"
#include "veritas/api/run_result_document.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#if defined(__SANITIZE_ADDRESS__)
#define TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TEST_ASAN 1
#endif
#endif

namespace veritas::server {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

json drawer_job() {
  std::ifstream in(std::string(VERITAS_TEST_DATA_DIR) + "/drawer-job.json");
  json job = json::parse(in);
  job["user_models"] = json::array({"preset:fully-capable"});
  job["params"]["repetitions"] = 1;
  return job;
}

/// The drawer job with a long wait first: a run that takes seconds of wall clock, stepping.
json long_job() {
  json job = drawer_job();
  auto& children = job["scenario"]["root"]["children"];
  children.insert(children.begin(), json{{"name", "pause"}, {"action", {{"type", "wait"}, {"seconds", 100}}}});
  return job;
}

std::string request(const json& spec, int run, const std::string& hook = "", int stream_every = 1, int record_every = 10,
                    const std::string& job_id = "job-1") {
  return json{{"type", "run"},
              {"job_id", job_id},
              {"run", run},
              {"user_index", 0},
              {"repetition", 0},
              {"spec", spec},
              {"assets", json::object()},
              {"stream_every_n_steps", stream_every},
              {"record_every_n_steps", record_every},
              {"test_hook", hook}}
      .dump();
}

std::vector<unsigned char> base64_decode(const std::string& s) {
  std::vector<unsigned char> out;
  unsigned v = 0;
  int bits = 0;
  for (char c : s) {
    int d;
    if (c >= 'A' && c <= 'Z') d = c - 'A';
    else if (c >= 'a' && c <= 'z') d = c - 'a' + 26;
    else if (c >= '0' && c <= '9') d = c - '0' + 52;
    else if (c == '+') d = 62;
    else if (c == '/') d = 63;
    else break;
    v = v << 6 | static_cast<unsigned>(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>(v >> bits & 0xFF));
    }
  }
  return out;
}

/// Everything the pool reported, in order, with waits that have deadlines.
struct Recorder {
  struct Message {
    std::string job;
    int run;
    std::string type;
    std::string line;
  };
  struct Exit {
    std::string job;
    int run;
    RunExit exit;
  };
  // Recursive: the wait predicates below use the same locked accessors as the test body.
  std::recursive_mutex mutex;
  std::condition_variable_any changed;
  std::vector<Message> messages;
  std::vector<Exit> exits;
  std::vector<std::string> order;  // "message:<run>" / "exit:<run>"
  int idles = 0;

  WorkerEvents events() {
    WorkerEvents e;
    e.on_message = [this](const std::string& job, int run, std::string_view type, const std::string& line) {
      std::lock_guard lock(mutex);
      messages.push_back({job, run, std::string(type), line});
      order.push_back("message:" + std::to_string(run));
      changed.notify_all();
    };
    e.on_exit = [this](const std::string& job, int run, const RunExit& exit) {
      std::lock_guard lock(mutex);
      exits.push_back({job, run, exit});
      order.push_back("exit:" + std::to_string(run));
      changed.notify_all();
    };
    e.on_idle = [this] {
      std::lock_guard lock(mutex);
      ++idles;
      changed.notify_all();
    };
    return e;
  }
  template <class Predicate>
  bool wait(Predicate p, std::chrono::milliseconds timeout = 60s) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, timeout, [&] { return p(); });
  }
  std::optional<Exit> exit_of(int run) {
    std::lock_guard lock(mutex);
    for (const Exit& e : exits)
      if (e.run == run) return e;
    return std::nullopt;
  }
  bool has_exit(int run) { return exit_of(run).has_value(); }
  int messages_of(int run, std::string_view type) {
    std::lock_guard lock(mutex);
    int n = 0;
    for (const Message& m : messages) n += m.run == run && m.type == type ? 1 : 0;
    return n;
  }
};

WorkerPoolOptions options(int workers = 1) {
  WorkerPoolOptions o;
  o.worker_executable = VERITAS_WORKER_EXE;
  o.workers = workers;
  o.test_hooks = true;
  return o;
}

bool wait_until(const std::function<bool()>& p, std::chrono::milliseconds timeout = 30s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!p()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(10ms);  // the test polls the pool's state; the pool itself never sleeps
  }
  return true;
}

/// Submits once a worker is idle (workers say "ready" a moment after start).
bool submit_when_idle(WorkerPool& pool, RunRequest r) {
  bool accepted = false;
  wait_until([&] { return (accepted = pool.idle_workers() > 0 && pool.submit(r)); });
  return accepted;
}

TEST(WorkerPool, RunStreamsStepsTasksSeriesAndDone) {
  Recorder rec;
  WorkerPool pool(options(), rec.events());
  pool.start();
  const json spec = drawer_job();
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(spec, 0, "", 1, 10)}));
  ASSERT_TRUE(rec.wait([&] { return !rec.exits.empty(); }));
  ASSERT_TRUE(pool.wait_idle(10));

  const Recorder::Exit exit = *rec.exit_of(0);
  ASSERT_EQ(exit.exit.kind, RunExit::Kind::Done) << exit.exit.reason;
  EXPECT_EQ(rec.order.back(), "exit:0");  // done last
  const json done = json::parse(exit.exit.done_line);
  EXPECT_EQ(done["type"], "done");
  EXPECT_EQ(done["status"], "finished");
  EXPECT_EQ(done["outcome"], "success");
  EXPECT_TRUE(done["failure"].is_null());
  EXPECT_EQ(done["run_finished"]["type"], "run_finished");
  EXPECT_EQ(done["run_finished"]["outcome"], "success");

  // The same numbers as veritas-sim: run_study of the same spec, summarised the same way.
  const sim::StudySpec study = api::validate_job(spec, [](const std::string&) { return std::nullopt; });
  const sim::StudyResult local = sim::run_study(study);
  sim::StudyResult remote = local;
  remote.users[0].runs[0] = api::run_result_from_json(done["result"]);
  const std::vector<const sim::Skeleton*> skeletons = {&study.users[0].skeleton};
  EXPECT_EQ(api::results_summary(remote, skeletons, study.name, "succeeded"), api::results_summary(local, skeletons, study.name, "succeeded"));
  EXPECT_EQ(done["document"], api::run_document(local, study.users[0].skeleton, 0, 0));
  const long steps = local.users[0].runs[0].steps;

  // Steps in order, every step (N = 1), each the CONTRACT §3 step message.
  long last_step = 0;
  int task_events = 0, series_samples = 0;
  std::size_t step_bytes = 0, step_messages = 0;
  bool root_running = false, root_succeeded = false;
  const sim::Skeleton& skeleton = study.users[0].skeleton;
  for (const Recorder::Message& m : rec.messages) {
    EXPECT_EQ(m.job, "job-1");
    const json j = json::parse(m.line);
    EXPECT_EQ(j["type"], m.type);
    EXPECT_EQ(j["run"], 0);
    if (m.type == "step") {
      EXPECT_TRUE(m.line.starts_with(R"({"type":"step",)"));  // type first (CONTRACT §3)
      EXPECT_EQ(j["step"].get<long>(), last_step + 1);
      last_step = j["step"].get<long>();
      EXPECT_NEAR(j["t"].get<double>(), static_cast<double>(last_step) * study.params.time_step_s, 1e-6);
      ASSERT_EQ(j["bones"].size(), skeleton.bones.size());
      for (const json& b : j["bones"]) ASSERT_EQ(b.size(), 7u);
      ASSERT_EQ(j["objects"].size(), study.scene.objects.size());
      ASSERT_EQ(j["joints"].size(), skeleton.joints.size());
      for (std::size_t k = 0; k < skeleton.joints.size(); ++k) ASSERT_EQ(j["joints"][k].size(), skeleton.joints[k].dofs.size());
      step_bytes += m.line.size();
      ++step_messages;
    } else if (m.type == "task") {
      ++task_events;
      if (j["task"] == "open-drawer" && j["state"] == "Running") root_running = true;
      if (j["task"] == "open-drawer" && j["state"] == "Succeeded") root_succeeded = true;
      EXPECT_TRUE(j.contains("t") && j.contains("message"));
    } else if (m.type == "series") {
      const std::vector<unsigned char> bytes = base64_decode(j["data"].get<std::string>());
      const auto samples = api::decode_motion_samples(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      EXPECT_EQ(static_cast<int>(samples.size()), j["samples"].get<int>());
      for (const api::MotionSample& s : samples) {
        EXPECT_EQ(s.dof_angles_rad.size(), static_cast<std::size_t>(skeleton.dof_count));
        EXPECT_EQ(s.dof_velocities_rad_s.size(), static_cast<std::size_t>(skeleton.dof_count));
        EXPECT_EQ(s.joint_torques_nm.size(), 3 * skeleton.joints.size());
        EXPECT_EQ(s.object_poses.size(), api::kObjectPoseValues * study.scene.objects.size()) << "every object's pose (scene.glb moves the moveables)";
      }
      series_samples += static_cast<int>(samples.size());
    }
  }
  EXPECT_EQ(last_step, steps);
  EXPECT_TRUE(root_running);
  EXPECT_TRUE(root_succeeded);
  EXPECT_EQ(task_events, static_cast<int>(local.users[0].runs[0].events.size()));
  EXPECT_EQ(series_samples, static_cast<int>(steps / 10));
  ASSERT_GT(step_messages, 0u);
  std::printf("step message: %zu bytes on average (%zu messages)\n", step_bytes / step_messages, step_messages);
  EXPECT_EQ(pool.restarts(), 0u);
}

/// A live child process of this one: its nice value (/proc/<pid>/stat field 19; the command name in
/// field 2 may hold spaces, so fields are counted after ')') and its autogroup's, where the kernel
/// schedules by autogroups (/proc/<pid>/autogroup: "/autogroup-N nice K").
struct ChildPriority {
  int nice = 0;
  std::optional<int> autogroup_nice;
};
std::vector<ChildPriority> children_priority() {
  std::vector<ChildPriority> out;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(entry.path() / "stat");
    std::string stat;
    if (!std::getline(in, stat)) continue;
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 2));  // field 3 onwards
    std::vector<std::string> f{std::istream_iterator<std::string>(fields), {}};
    if (f.size() < 17 || std::stol(f[1]) != getpid() || f[0] == "Z") continue;
    ChildPriority c;
    c.nice = std::stoi(f[16]);
    std::ifstream group(entry.path() / "autogroup");
    std::string label, word;
    int value = 0;
    if (group >> label >> word >> value && word == "nice") c.autogroup_nice = value;
    out.push_back(c);
  }
  return out;
}

TEST(WorkerPool, WorkersRunBelowTheServersPrioritySoTheApiAndABrowserStayFirst) {
  errno = 0;
  const int own = getpriority(PRIO_PROCESS, 0);
  ASSERT_EQ(errno, 0);
  const bool autogroups = std::filesystem::exists("/proc/self/autogroup");
  for (const int increment : {10, 0}) {
    Recorder rec;
    WorkerPoolOptions o = options(2);
    o.nice_increment = increment;
    WorkerPool pool(o, rec.events());
    pool.start();
    ASSERT_TRUE(wait_until([&] { return pool.idle_workers() == 2; }));
    const std::vector<ChildPriority> children = children_priority();
    ASSERT_EQ(children.size(), 2u) << "the pool's two workers are this process's only children";
    for (const ChildPriority& c : children) {
      EXPECT_EQ(c.nice, std::min(19, own + increment)) << "increment " << increment;
      // Under autogroup scheduling a process's nice ranks it only within its session: the worker's
      // own session must be niced too, or it takes a full share from a browser in another session.
      if (autogroups && increment > 0) {
        EXPECT_EQ(c.autogroup_nice, std::min(19, own + increment));
      }
    }
    // Lower priority, not a different product: a run still finishes with its result.
    ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(drawer_job(), 0)}));
    ASSERT_TRUE(rec.wait([&] { return !rec.exits.empty(); }));
    EXPECT_EQ(rec.exit_of(0)->exit.kind, RunExit::Kind::Done) << rec.exit_of(0)->exit.reason;
  }
}

TEST(WorkerPool, AbortingWorkerFailsOnlyItsRunAndIsReplaced) {
  Recorder rec;
  WorkerPool pool(options(2), rec.events());
  pool.start();
  ASSERT_TRUE(wait_until([&] { return pool.idle_workers() == 2; }));
  ASSERT_TRUE(pool.submit({"job-1", 0, request(long_job(), 0, "abort")}));
  ASSERT_TRUE(pool.submit({"job-1", 1, request(drawer_job(), 1)}));
  ASSERT_TRUE(rec.wait([&] { return rec.exits.size() == 2; }));
  const auto crashed = rec.exit_of(0), done = rec.exit_of(1);
  EXPECT_EQ(crashed->exit.kind, RunExit::Kind::Crashed);
  EXPECT_NE(crashed->exit.reason.find("SIGABRT"), std::string::npos) << crashed->exit.reason;
  EXPECT_EQ(done->exit.kind, RunExit::Kind::Done) << done->exit.reason;

  ASSERT_TRUE(wait_until([&] { return pool.live_workers() == 2 && pool.idle_workers() == 2; }));
  EXPECT_EQ(pool.restarts(), 1u);
  ASSERT_TRUE(pool.submit({"job-1", 2, request(drawer_job(), 2)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(2); }));
  EXPECT_EQ(rec.exit_of(2)->exit.kind, RunExit::Kind::Done) << rec.exit_of(2)->exit.reason;
}

TEST(WorkerPool, AbortOnceCrashesTheFirstAttemptOnly) {
  const std::string marker = (std::filesystem::temp_directory_path() / ("veritas-abort-once-" + std::to_string(getpid()))).string();
  std::filesystem::remove(marker);
  Recorder rec;
  WorkerPool pool(options(), rec.events());
  pool.start();
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(drawer_job(), 0, "abort_once:" + marker)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(0); }));
  EXPECT_EQ(rec.exit_of(0)->exit.kind, RunExit::Kind::Crashed);
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 1, request(drawer_job(), 1, "abort_once:" + marker)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(1); }));
  EXPECT_EQ(rec.exit_of(1)->exit.kind, RunExit::Kind::Done) << rec.exit_of(1)->exit.reason;
  std::filesystem::remove(marker);
}

TEST(WorkerPool, MemoryBoundFailsTheRun) {
#ifdef TEST_ASAN
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: RLIMIT_AS/RLIMIT_DATA would stop the worker from starting, "
                  "so sanitizer builds run workers without a memory bound";
#endif
  Recorder rec;
  WorkerPoolOptions o = options();
  o.memory_limit_bytes = std::size_t{512} << 20;
  WorkerPool pool(o, rec.events());
  pool.start();
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(drawer_job(), 0, "exhaust_memory")}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(0); }));
  const RunExit exit = rec.exit_of(0)->exit;
  EXPECT_EQ(exit.kind, RunExit::Kind::MemoryExceeded) << exit.reason;
  EXPECT_EQ(exit.reason, "memory bound of 512 MiB exceeded");
  // A normal run fits in the same bound, on the replacement worker.
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 1, request(drawer_job(), 1)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(1); }));
  EXPECT_EQ(rec.exit_of(1)->exit.kind, RunExit::Kind::Done) << rec.exit_of(1)->exit.reason;
}

TEST(WorkerPool, TimeBoundKillsAHungRun) {
  Recorder rec;
  WorkerPoolOptions o = options();
  o.run_wall_limit_s = 1;
  WorkerPool pool(o, rec.events());
  pool.start();
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(drawer_job(), 0, "hang")}));
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(0); }, 10s));
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const RunExit exit = rec.exit_of(0)->exit;
  EXPECT_EQ(exit.kind, RunExit::Kind::TimeExceeded) << exit.reason;
  EXPECT_EQ(exit.reason, "time bound of 1 s exceeded");
  EXPECT_GE(waited, 0.9);
  EXPECT_LT(waited, 3.0);
  ASSERT_TRUE(wait_until([&] { return pool.idle_workers() == 1; }));
}

TEST(WorkerPool, StopRunEndsAtAStepBoundary) {
  Recorder rec;
  WorkerPool pool(options(), rec.events());
  pool.start();
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(long_job(), 0)}));
  ASSERT_TRUE(rec.wait([&] { return rec.messages_of(0, "step") >= 5; }));
  pool.stop_run("job-2", 0);  // another job's run 0: not this one
  pool.stop_run("job-1", 0);
  const auto start = std::chrono::steady_clock::now();
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(0); }, 5s));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  const RunExit exit = rec.exit_of(0)->exit;
  EXPECT_EQ(exit.kind, RunExit::Kind::Cancelled) << exit.reason;
  EXPECT_EQ(json::parse(exit.done_line), (json{{"type", "done"}, {"run", 0}, {"status", "cancelled"}}));
  // The same worker, reused: the stop does not leak into its next run.
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 1, request(drawer_job(), 1)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(1); }));
  EXPECT_EQ(rec.exit_of(1)->exit.kind, RunExit::Kind::Done) << rec.exit_of(1)->exit.reason;
  EXPECT_EQ(pool.restarts(), 0u);
}

TEST(WorkerPool, InvalidJobIsAnErrorNotACrash) {
  Recorder rec;
  WorkerPool pool(options(), rec.events());
  pool.start();
  std::ifstream in(std::string(VERITAS_TEST_DATA_DIR) + "/bad-job.json");
  const json bad = json::parse(in);
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 0, request(bad, 0)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(0); }));
  const RunExit exit = rec.exit_of(0)->exit;
  EXPECT_EQ(exit.kind, RunExit::Kind::Error);
  EXPECT_NE(exit.reason.find("/scene/objects/2/mass_kg"), std::string::npos) << exit.reason;
  EXPECT_EQ(json::parse(exit.done_line)["type"], "error");
  ASSERT_TRUE(submit_when_idle(pool, {"job-1", 1, request(drawer_job(), 1)}));
  ASSERT_TRUE(rec.wait([&] { return rec.has_exit(1); }));
  EXPECT_EQ(rec.exit_of(1)->exit.kind, RunExit::Kind::Done);
  EXPECT_EQ(pool.restarts(), 0u);
  EXPECT_EQ(pool.live_workers(), 1);
}

TEST(WorkerPool, ShutdownWithRunningRunsReturnsPromptly) {
  Recorder rec;
  WorkerPool pool(options(2), rec.events());
  pool.start();
  ASSERT_TRUE(wait_until([&] { return pool.idle_workers() == 2; }));
  ASSERT_TRUE(pool.submit({"job-1", 0, request(long_job(), 0)}));
  ASSERT_TRUE(pool.submit({"job-1", 1, request(drawer_job(), 1, "hang")}));
  ASSERT_TRUE(rec.wait([&] { return rec.messages_of(0, "step") > 0; }));
  const auto start = std::chrono::steady_clock::now();
  pool.shutdown();
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  ASSERT_EQ(rec.exits.size(), 2u);  // exactly once each, before shutdown returned
  EXPECT_EQ(rec.exit_of(0)->exit.kind, RunExit::Kind::Cancelled) << rec.exit_of(0)->exit.reason;
  EXPECT_EQ(rec.exit_of(1)->exit.kind, RunExit::Kind::Cancelled) << rec.exit_of(1)->exit.reason;
  EXPECT_EQ(pool.live_workers(), 0);
  EXPECT_FALSE(pool.submit({"job-1", 2, request(drawer_job(), 2)}));
}

}  // namespace
}  // namespace veritas::server

// WebSocket fan-out: N stream clients on one running study (bench/README-server.md).
//
// Submits a study to a veritas-server, connects N clients to GET /api/v1/jobs/{id}/stream right
// after the submit (each on its own thread, Beast's synchronous websocket; they wait on one signal
// and connect together), reads everything until the server closes after job_finished, and
// reports per client: messages, step messages, bytes per step message, steps missing inside a run
// (gaps), whether every client got the same step messages, and the server's
// veritas_stream_messages_dropped_total over the run (from /metrics before and after), wall time.
//
//   bench_ws_fanout [--port P --key K | --server EXE [--workers N] [--io-threads N]]
//                   [--clients 50] [--example automotive-handle] [--repetitions 4]
//                   [--user-models fully-capable,elderly] [--level L] [--every-n-steps 0,5,10,20]
//                   [--short] [--require-no-drops] [--timeout-s 600] [--json]
//
// --port/--key (or VERITAS_BENCH_PORT / VERITAS_BENCH_KEY) target a running server; --server starts
// one itself (ephemeral loopback port, a temporary data dir, key bench:bench-secret-key-1) and
// stops it at the end. --every-n-steps takes a list: one study per value, one after the other on
// the same server; 0 leaves params.stream unset (the server's default rate). --short is the ctest
// smoke run: workplace-drawer-below, one repetition of the elderly preset.
//
// The clients do as little as they can per message (the type, run and step are found by string
// search, a step message is hashed, not parsed), so that a slow reader is the server's doing, not
// this program's; they still share the machine's cores with the server and the worker.
#include "veritas/api/params_document.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char* kLaunchKey = "bench-secret-key-1";

struct Options {
  unsigned short port = 0;
  std::string key;
  std::string server_exe;
  int workers = 1;
  int io_threads = 2;
  int clients = 50;
  std::string example = "automotive-handle";
  int repetitions = 4;
  std::vector<std::string> user_models = {"fully-capable", "elderly"};
  int level = -1;  ///< -1: the example's
  std::vector<int> every_n = {0};
  bool require_no_drops = false;
  double timeout_s = 600;
  bool json_out = false;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "bench_ws_fanout: " << why << "\n"
            << "usage: bench_ws_fanout [--port P --key K | --server EXE [--workers N] [--io-threads N]] [--clients N]\n"
               "         [--example NAME] [--repetitions N] [--user-models A,B] [--level L] [--every-n-steps 0,5,...]\n"
               "         [--short] [--require-no-drops] [--timeout-s S] [--json]\n";
  std::exit(2);
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

Options parse(int argc, char** argv) {
  Options o;
  if (const char* p = std::getenv("VERITAS_BENCH_PORT")) o.port = static_cast<unsigned short>(std::atoi(p));
  if (const char* k = std::getenv("VERITAS_BENCH_KEY")) o.key = k;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " takes a value");
      return argv[++i];
    };
    if (a == "--port") o.port = static_cast<unsigned short>(std::atoi(value().c_str()));
    else if (a == "--key") o.key = value();
    else if (a == "--server") o.server_exe = value();
    else if (a == "--workers") o.workers = std::atoi(value().c_str());
    else if (a == "--io-threads") o.io_threads = std::atoi(value().c_str());
    else if (a == "--clients") o.clients = std::atoi(value().c_str());
    else if (a == "--example") o.example = value();
    else if (a == "--repetitions") o.repetitions = std::atoi(value().c_str());
    else if (a == "--user-models") o.user_models = split(value());
    else if (a == "--level") o.level = std::atoi(value().c_str());
    else if (a == "--every-n-steps") {
      o.every_n.clear();
      for (const auto& v : split(value())) o.every_n.push_back(std::atoi(v.c_str()));
    } else if (a == "--short") {
      o.example = "workplace-drawer-below";
      o.repetitions = 1;
      o.user_models = {"elderly"};
    } else if (a == "--require-no-drops") o.require_no_drops = true;
    else if (a == "--timeout-s") o.timeout_s = std::atof(value().c_str());
    else if (a == "--json") o.json_out = true;
    else if (a == "--help" || a == "-h") usage("help");
    else usage("unknown argument " + a);
  }
  if (o.server_exe.empty() && (o.port == 0 || o.key.empty())) usage("give --server EXE, or --port and --key of a running server");
  if (!o.server_exe.empty()) o.key = kLaunchKey;
  if (o.clients < 0 || o.every_n.empty() || o.user_models.empty()) usage("nothing to do");
  return o;
}

// --- HTTP --------------------------------------------------------------------------------------

struct Reply {
  unsigned status = 0;
  std::string body;
};

Reply request(unsigned short port, const std::string& key, http::verb method, const std::string& target,
              const std::string& body = "") {
  net::io_context io;
  beast::tcp_stream stream(io);
  stream.expires_after(std::chrono::seconds(60));
  stream.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> req{method, target, 11};
  req.set(http::field::host, "127.0.0.1");
  if (!key.empty()) req.set(http::field::authorization, "Bearer " + key);
  if (method == http::verb::post) {
    req.set(http::field::content_type, "application/json");
    req.body() = body;
  }
  req.keep_alive(false);
  req.prepare_payload();
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(1u << 30);
  http::read(stream, buffer, parser);
  beast::error_code ec;
  stream.socket().shutdown(tcp::socket::shutdown_both, ec);
  return {parser.get().result_int(), parser.get().body()};
}

/// A counter of the Prometheus text (the sum over its label sets), 0 when absent.
double metric(const std::string& text, const std::string& name) {
  double sum = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(name, 0) != 0) continue;
    const char next = line.size() > name.size() ? line[name.size()] : '\0';
    if (next != ' ' && next != '{') continue;
    sum += std::atof(line.c_str() + line.rfind(' ') + 1);
  }
  return sum;
}

/// User + system CPU seconds of a process (its own threads, not its children), -1 if unknown.
double process_cpu_s(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream fields(stat.substr(close + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14) utime = std::atof(f.c_str());
    if (i == 15) stime = std::atof(f.c_str());
  }
  return (utime + stime) / static_cast<double>(::sysconf(_SC_CLK_TCK));
}

// --- the server, when launched here ------------------------------------------------------------

class LaunchedServer {
 public:
  LaunchedServer(const Options& o) {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("veritas-bench-ws-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(dir_);
    std::vector<std::string> args = {o.server_exe, "--listen", "127.0.0.1:0", "--data-dir", dir_.string(),
                                     "--workers", std::to_string(o.workers), "--io-threads", std::to_string(o.io_threads),
                                     "--api-key", std::string("bench:") + kLaunchKey, "--rate-limit", "1000000",
                                     "--log-format", "json"};
    const std::string log = (dir_ / "server.log").string();
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(argv[0], argv.data());
      std::_Exit(127);
    }
    const auto deadline = Clock::now() + std::chrono::seconds(60);
    while (Clock::now() < deadline) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("veritas-server exited at start; its log: " + log);
      }
      unsigned p = 0;
      if (std::ifstream in(dir_ / "port"); in >> p && p > 0) {
        port_ = static_cast<unsigned short>(p);
        while (Clock::now() < deadline) {
          try {
            if (request(port_, "", http::verb::get, "/readyz").status == 200) return;
          } catch (const std::exception&) {
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw std::runtime_error("veritas-server did not become ready; its log: " + log);
  }
  ~LaunchedServer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      const auto deadline = Clock::now() + std::chrono::seconds(30);
      int status = 0;
      while (Clock::now() < deadline && ::waitpid(pid_, &status, WNOHANG) != pid_)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (Clock::now() >= deadline) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
      }
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  unsigned short port() const { return port_; }
  pid_t pid() const { return pid_; }

 private:
  fs::path dir_;
  pid_t pid_ = -1;
  unsigned short port_ = 0;
};

// --- the stream clients ------------------------------------------------------------------------

struct StepSeen {
  int run;
  long step;
  std::size_t hash;
  bool operator==(const StepSeen&) const = default;
};

struct ClientResult {
  bool connected = false;
  std::string error;
  long messages = 0;
  long steps = 0;
  long step_bytes = 0;
  long other_bytes = 0;
  std::map<std::string, long> by_type;
  std::vector<StepSeen> seen;
  bool job_finished = false;
  bool closed_normally = false;
  double connected_after_s = 0;  ///< after the submit answered
  double done_after_s = 0;
};

/// An integer after `"name":` in a message, found without parsing it.
long field(std::string_view text, std::string_view quoted_name_colon) {
  const auto at = text.find(quoted_name_colon);
  if (at == std::string_view::npos) return -1;
  return std::strtol(text.data() + at + quoted_name_colon.size(), nullptr, 10);
}

void run_client(unsigned short port, const std::string& key, const std::string& job_id, Clock::time_point submitted,
                double timeout_s, ClientResult& r) {
  try {
    net::io_context io;
    websocket::stream<beast::tcp_stream> ws(io);
    beast::get_lowest_layer(ws).expires_after(std::chrono::seconds(30));
    beast::get_lowest_layer(ws).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    ws.read_message_max(64u << 20);
    ws.handshake("127.0.0.1", "/api/v1/jobs/" + job_id + "/stream?access_token=" + key);
    r.connected = true;
    r.connected_after_s = std::chrono::duration<double>(Clock::now() - submitted).count();
    beast::get_lowest_layer(ws).expires_after(std::chrono::milliseconds(static_cast<long>(timeout_s * 1000)));
    beast::flat_buffer buffer;
    r.seen.reserve(1 << 16);
    for (;;) {
      beast::error_code ec;
      ws.read(buffer, ec);
      if (ec) {
        r.closed_normally = ec == websocket::error::closed && ws.reason().code == websocket::close_code::normal;
        if (!r.closed_normally) r.error = ec.message();
        break;
      }
      const auto data = buffer.cdata();
      const std::string_view text(static_cast<const char*>(data.data()), data.size());
      ++r.messages;
      if (text.rfind(R"({"type":"step")", 0) == 0) {
        ++r.steps;
        r.step_bytes += static_cast<long>(text.size());
        r.seen.push_back({static_cast<int>(field(text, R"("run":)")), field(text, R"("step":)"), std::hash<std::string_view>{}(text)});
      } else {
        r.other_bytes += static_cast<long>(text.size());
        const auto j = json::parse(text, nullptr, false);
        const std::string type = j.is_object() ? j.value("type", "?") : "?";
        ++r.by_type[type];
        if (type == "job_finished") r.job_finished = true;
      }
      buffer.consume(buffer.size());
    }
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.done_after_s = std::chrono::duration<double>(Clock::now() - submitted).count();
}

// --- one study ---------------------------------------------------------------------------------

struct StudyResult {
  int every_n = 0;  ///< 0: the server's default (params.stream unset)
  int effective_every_n = 1;
  std::string job_id, status;
  int runs = 0;
  long published_steps = 0;  ///< distinct (run, step) seen by any client
  double drops = 0, sent = 0;
  double wall_s = 0;
  long msgs_min = 0, msgs_max = 0, steps_min = 0, steps_max = 0;
  double steps_mean = 0, bytes_per_step = 0;
  long gaps_total = 0;        ///< step messages missing inside a run, summed over clients
  long clients_with_gaps = 0;
  long late_steps_max = 0;    ///< steps a client missed before it joined (not drops)
  bool identical = false;     ///< every client's step sequence the same
  int distinct_sequences = 0;
  bool identical_after_join = false;  ///< the same from the latest first step any client saw
  double server_cpu_s = -1;           ///< veritas-server's own CPU time over the study (launched only)
  double clients_cpu_s = 0;           ///< this program's CPU time over the study
  bool all_finished = false;
  int failed_clients = 0;
  std::string first_error;
  double connect_max_s = 0;
};

StudyResult run_study(const Options& o, unsigned short port, int every_n, pid_t server_pid) {
  StudyResult s;
  s.every_n = every_n;
  const Reply ex = request(port, o.key, http::verb::get, "/api/v1/examples/" + o.example);
  if (ex.status != 200) throw std::runtime_error("GET example " + o.example + ": " + std::to_string(ex.status) + " " + ex.body);
  json spec = json::parse(ex.body);
  spec["name"] = "bench-ws-fanout-" + o.example;
  spec["params"]["repetitions"] = o.repetitions;
  if (o.level >= 0) spec["params"]["level"] = o.level;
  spec["user_models"] = json::array();
  for (const auto& u : o.user_models) spec["user_models"].push_back("preset:" + u);
  if (every_n > 0) spec["params"]["stream"] = {{"every_n_steps", every_n}};
  s.effective_every_n = every_n > 0 ? every_n : veritas::api::RunParams{}.stream.every_n_steps;  // the default of params.stream

  const std::string metrics_before = request(port, "", http::verb::get, "/metrics").body;
  const double server_cpu_before = server_pid > 0 ? process_cpu_s(server_pid) : -1;
  const double self_cpu_before = process_cpu_s(::getpid());

  // The clients wait for the job id and connect together once the submit has answered.
  std::vector<ClientResult> results(static_cast<std::size_t>(o.clients));
  std::mutex m;
  std::condition_variable cv;
  std::string job_id;
  bool go = false;
  Clock::time_point submitted;
  std::vector<std::thread> threads;
  for (int c = 0; c < o.clients; ++c)
    threads.emplace_back([&, c] {
      {
        std::unique_lock lock(m);
        cv.wait(lock, [&] { return go; });
      }
      if (!job_id.empty()) run_client(port, o.key, job_id, submitted, o.timeout_s, results[static_cast<std::size_t>(c)]);
    });

  const auto t0 = Clock::now();
  Reply sub;
  try {
    sub = request(port, o.key, http::verb::post, "/api/v1/jobs", spec.dump());
  } catch (...) {
    sub.status = 0;
  }
  {
    std::lock_guard lock(m);
    if (sub.status == 202) job_id = json::parse(sub.body).at("id").get<std::string>();
    submitted = Clock::now();
    go = true;
  }
  cv.notify_all();
  for (auto& t : threads) t.join();
  if (job_id.empty()) throw std::runtime_error("POST /api/v1/jobs: " + std::to_string(sub.status) + " " + sub.body);
  s.job_id = job_id;

  // The job is terminal once job_finished went out; wait for the store to say so too.
  json job;
  for (int i = 0; i < 600; ++i) {
    job = json::parse(request(port, o.key, http::verb::get, "/api/v1/jobs/" + job_id).body);
    const std::string st = job.value("status", "");
    if (st == "succeeded" || st == "failed" || st == "cancelled") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  s.wall_s = o.clients == 0 ? std::chrono::duration<double>(Clock::now() - submitted).count() : 0;
  for (const auto& r : results) s.wall_s = std::max(s.wall_s, r.done_after_s);
  if (server_pid > 0) s.server_cpu_s = process_cpu_s(server_pid) - server_cpu_before;
  s.clients_cpu_s = process_cpu_s(::getpid()) - self_cpu_before;
  s.wall_s += std::chrono::duration<double>(submitted - t0).count();
  s.status = job.value("status", "?");
  if (job.contains("progress")) s.runs = job["progress"].value("runs_total", 0);
  const std::string metrics_after = request(port, "", http::verb::get, "/metrics").body;
  s.drops = metric(metrics_after, "veritas_stream_messages_dropped_total") - metric(metrics_before, "veritas_stream_messages_dropped_total");
  s.sent = metric(metrics_after, "veritas_stream_messages_sent_total") - metric(metrics_before, "veritas_stream_messages_sent_total");

  // Per client: counts, gaps inside a run (consecutive step messages of a run are every_n apart,
  // except the run's last, which the worker always sends), and how much it missed before it joined.
  std::map<std::pair<int, long>, int> all_steps;
  for (const auto& r : results)
    for (const auto& x : r.seen) all_steps[{x.run, x.step}] = 1;
  s.published_steps = static_cast<long>(all_steps.size());
  std::vector<std::pair<int, long>> universe;
  for (const auto& [k, v] : all_steps) universe.push_back(k);

  s.msgs_min = s.steps_min = std::numeric_limits<long>::max();
  long step_bytes = 0, step_count = 0;
  s.all_finished = true;
  std::vector<const std::vector<StepSeen>*> sequences;
  for (const auto& r : results) {
    if (!r.connected || !r.job_finished || !r.closed_normally) {
      ++s.failed_clients;
      if (s.first_error.empty()) s.first_error = r.error.empty() ? "no job_finished" : r.error;
    }
    s.all_finished = s.all_finished && r.job_finished;
    s.msgs_min = std::min(s.msgs_min, r.messages);
    s.msgs_max = std::max(s.msgs_max, r.messages);
    s.steps_min = std::min(s.steps_min, r.steps);
    s.steps_max = std::max(s.steps_max, r.steps);
    s.steps_mean += static_cast<double>(r.steps) / o.clients;
    step_bytes += r.step_bytes;
    step_count += r.steps;
    s.connect_max_s = std::max(s.connect_max_s, r.connected_after_s);
    long gaps = 0;
    for (std::size_t i = 1; i < r.seen.size(); ++i) {
      const auto& a = r.seen[i - 1];
      const auto& b = r.seen[i];
      // The worker streams every step that is a multiple of N (and a run's last): the multiples
      // of N strictly between a and b are what this client did not get.
      const long k = s.effective_every_n;
      if (a.run == b.run) {
        gaps += std::max<long>(0, (b.step - 1) / k - a.step / k);
        continue;
      }
      // Across runs: the end of a's run (and any run between) as the other clients saw it, and
      // the start of b's run, which begins at step N.
      const auto lo = std::upper_bound(universe.begin(), universe.end(), std::make_pair(a.run, a.step));
      const auto run_b = std::lower_bound(universe.begin(), universe.end(), std::make_pair(b.run, std::numeric_limits<long>::min()));
      gaps += std::max<long>(0, static_cast<long>(run_b - lo)) + std::max<long>(0, (b.step - 1) / k);
    }
    s.gaps_total += gaps;
    if (gaps > 0) ++s.clients_with_gaps;
    if (!r.seen.empty()) {
      const long late = static_cast<long>(std::lower_bound(universe.begin(), universe.end(), std::make_pair(r.seen.front().run, r.seen.front().step)) - universe.begin());
      s.late_steps_max = std::max(s.late_steps_max, late);
    }
    sequences.push_back(&r.seen);
  }
  if (s.msgs_min == std::numeric_limits<long>::max()) s.msgs_min = s.steps_min = 0;
  s.bytes_per_step = step_count > 0 ? static_cast<double>(step_bytes) / static_cast<double>(step_count) : 0;
  std::vector<const std::vector<StepSeen>*> distinct;
  for (const auto* q : sequences)
    if (std::none_of(distinct.begin(), distinct.end(), [&](const auto* d) { return *d == *q; })) distinct.push_back(q);
  s.distinct_sequences = static_cast<int>(distinct.size());
  s.identical = distinct.size() == 1;
  // The same once every client had joined: from the latest first step any client saw.
  std::pair<int, long> join{-1, -1};
  for (const auto* q : sequences)
    if (!q->empty()) join = std::max(join, std::make_pair(q->front().run, q->front().step));
  std::vector<std::vector<StepSeen>> tails;
  for (const auto* q : sequences) {
    const auto from = std::find_if(q->begin(), q->end(), [&](const StepSeen& x) { return std::make_pair(x.run, x.step) >= join; });
    std::vector<StepSeen> tail(from, q->end());
    if (std::none_of(tails.begin(), tails.end(), [&](const auto& t) { return t == tail; })) tails.push_back(std::move(tail));
  }
  s.identical_after_join = tails.size() <= 1;
  return s;
}

json to_json(const StudyResult& s, const Options& o) {
  return {{"every_n_steps", s.every_n}, {"effective_every_n_steps", s.effective_every_n}, {"clients", o.clients},
          {"job", s.job_id}, {"status", s.status}, {"runs", s.runs}, {"published_steps", s.published_steps},
          {"dropped", s.drops}, {"sent", s.sent}, {"wall_s", s.wall_s}, {"msgs_per_client_min", s.msgs_min},
          {"msgs_per_client_max", s.msgs_max}, {"steps_per_client_min", s.steps_min}, {"steps_per_client_max", s.steps_max},
          {"steps_per_client_mean", s.steps_mean}, {"bytes_per_step_msg", s.bytes_per_step}, {"gaps_total", s.gaps_total},
          {"clients_with_gaps", s.clients_with_gaps}, {"late_steps_max", s.late_steps_max}, {"identical", s.identical},
          {"distinct_sequences", s.distinct_sequences}, {"identical_after_join", s.identical_after_join},
          {"server_cpu_s", s.server_cpu_s}, {"clients_cpu_s", s.clients_cpu_s}, {"failed_clients", s.failed_clients},
          {"connect_max_s", s.connect_max_s}, {"error", s.first_error}};
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    std::optional<LaunchedServer> server;
    unsigned short port = o.port;
    if (!o.server_exe.empty()) {
      server.emplace(o);
      port = server->port();
    }
    std::printf("bench_ws_fanout: %d clients, %s x %d repetitions x [", o.clients, o.example.c_str(), o.repetitions);
    for (std::size_t i = 0; i < o.user_models.size(); ++i) std::printf("%s%s", i ? "," : "", o.user_models[i].c_str());
    std::printf("], server 127.0.0.1:%u\n", port);
    std::printf("%-13s %-9s %4s %9s %9s %9s %11s %11s %7s %9s %5s %9s %7s %8s %8s %6s\n", "every_n_steps", "status", "runs", "published",
                "sent", "dropped", "msgs/client", "steps/cl.", "B/step", "gaps", "late", "identical", "wall_s", "srv_cpu", "cl_cpu", "failed");
    bool ok = true;
    json all = json::array();
    for (const int n : o.every_n) {
      const StudyResult s = run_study(o, port, n, server ? server->pid() : -1);
      const std::string label = n > 0 ? std::to_string(n) : "default(" + std::to_string(veritas::api::RunParams{}.stream.every_n_steps) + ")";
      const std::string msgs = s.msgs_min == s.msgs_max ? std::to_string(s.msgs_min) : std::to_string(s.msgs_min) + "-" + std::to_string(s.msgs_max);
      const std::string steps = s.steps_min == s.steps_max ? std::to_string(s.steps_min) : std::to_string(s.steps_min) + "-" + std::to_string(s.steps_max);
      const std::string same = s.identical ? "yes" : s.identical_after_join ? "join" : "no(" + std::to_string(s.distinct_sequences) + ")";
      std::printf("%-13s %-9s %4d %9ld %9.0f %9.0f %11s %11s %7.0f %9ld %5ld %9s %7.2f %8.2f %8.2f %6d\n", label.c_str(), s.status.c_str(), s.runs,
                  s.published_steps, s.sent, s.drops, msgs.c_str(), steps.c_str(), s.bytes_per_step, s.gaps_total, s.late_steps_max,
                  same.c_str(), s.wall_s, s.server_cpu_s, s.clients_cpu_s, s.failed_clients);
      std::fflush(stdout);
      if (!s.first_error.empty()) std::printf("  first client error: %s\n", s.first_error.c_str());
      all.push_back(to_json(s, o));
      ok = ok && s.status == "succeeded" && s.failed_clients == 0 && (o.clients == 0 || (s.all_finished && s.steps_min > 0));
      if (o.require_no_drops) ok = ok && s.drops == 0 && s.gaps_total == 0;
    }
    if (o.json_out) std::cout << all.dump() << std::endl;
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "bench_ws_fanout: " << e.what() << "\n";
    return 1;
  }
}

#pragma once
// The pipe protocol between veritas-server's WorkerPool and veritas-worker (docs/workers.md).
// Requests go to the worker's stdin, replies come from its stdout, one JSON object per line, and
// every reply starts with {"type":"…" so the pool can route a line (a "done" line carries the
// whole result: megabytes) without parsing it. Header-only and JSON-free: the pool needs no
// JSON library to frame and route.
#include <csignal>
#include <string_view>

namespace veritas::worker_protocol {

// ---- request (pool -> worker), one line ----
// {"type":"run","job_id","run","user_index","repetition","spec","assets":{"id":"/abs/path"},
//  "stream_every_n_steps","record_every_n_steps","test_hook"}
inline constexpr std::string_view kTypeRun = "run";
inline constexpr std::string_view kFieldJobId = "job_id";
inline constexpr std::string_view kFieldRun = "run";
inline constexpr std::string_view kFieldUserIndex = "user_index";
inline constexpr std::string_view kFieldRepetition = "repetition";
inline constexpr std::string_view kFieldSpec = "spec";
inline constexpr std::string_view kFieldAssets = "assets";
inline constexpr std::string_view kFieldStreamEveryNSteps = "stream_every_n_steps";
inline constexpr std::string_view kFieldRecordEveryNSteps = "record_every_n_steps";
inline constexpr std::string_view kFieldTestHook = "test_hook";

// ---- replies (worker -> pool) ----
inline constexpr std::string_view kTypeReady = "ready";    ///< {"type":"ready","pid"}: signal handlers are in place
inline constexpr std::string_view kTypeStep = "step";      ///< CONTRACT §3 step message, forwarded verbatim
inline constexpr std::string_view kTypeTask = "task";      ///< CONTRACT §3 task message, forwarded verbatim
inline constexpr std::string_view kTypeSeries = "series";  ///< {"type":"series","run","chunk","encoding":"base64","data"}
/// {"type":"frame","run","index","t","eye","width","height","png"}: an eye frame (base64 PNG)
inline constexpr std::string_view kTypeFrame = "frame";
inline constexpr std::string_view kTypeDone = "done";      ///< the run ended: "status":"finished"|"cancelled"
inline constexpr std::string_view kTypeError = "error";    ///< {"type":"error","run","message"}: the run could not run
inline constexpr std::string_view kStatusFinished = "finished";
inline constexpr std::string_view kStatusCancelled = "cancelled";

/// Samples per "series" line (the last line of a run holds the rest).
inline constexpr int kSeriesChunkSamples = 200;

/// The "error" message of a run that ran out of its memory bound; the worker exits with
/// kExitMemoryExceeded right after it.
inline constexpr std::string_view kMemoryExceededMessage = "memory bound exceeded";
inline constexpr int kExitMemoryExceeded = 3;

/// Test hooks ("abort", "abort_once:<path>", "exhaust_memory", "hang") are honoured only when the
/// worker was started with this flag.
inline constexpr std::string_view kTestHooksFlag = "--test-hooks";

/// Stops the current run at its next step boundary. Sent with sigqueue() carrying the ordinal
/// (1, 2, …) of the request on the worker's stdin, so a stop that crosses the run's natural end
/// cannot cancel the next run; a plain kill(SIGUSR1) stops whatever runs.
inline constexpr int kStopSignal = SIGUSR1;

/// The "type" of a reply line, or "" when the line does not start with {"type":"….
constexpr std::string_view message_type(std::string_view line) {
  constexpr std::string_view prefix = R"({"type":")";
  if (!line.starts_with(prefix)) return {};
  const std::string_view rest = line.substr(prefix.size());
  const std::size_t end = rest.find('"');
  return end == std::string_view::npos ? std::string_view{} : rest.substr(0, end);
}

}  // namespace veritas::worker_protocol

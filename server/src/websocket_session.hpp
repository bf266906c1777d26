#pragma once
// One WebSocket client of GET /api/v1/jobs/{id}/stream (CONTRACT §3): a bounded queue of step
// messages (older steps are dropped for a slow reader, and counted), an unbounded one of lifecycle
// messages (few: tasks, runs, frames), and one async_write at a time (Beast's rule), all on the
// socket's strand.
#include "metrics.hpp"
#include "stream_hub.hpp"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <deque>
#include <memory>
#include <string>

namespace veritas::server {

class WebSocketSession : public StreamSubscriber, public std::enable_shared_from_this<WebSocketSession> {
 public:
  static constexpr std::size_t kMaxQueuedSteps = 64;

  WebSocketSession(boost::beast::tcp_stream stream, StreamHub& hub, Metrics& metrics, std::string job_id);
  ~WebSocketSession() override;

  /// Accepts the upgrade; `on_open` runs once the handshake is done (it subscribes to the hub).
  void run(boost::beast::http::request<boost::beast::http::string_body> request, std::function<void()> on_open);

  void offer_step(const Message& message, int run, long step) override;
  void deliver(const Message& message) override;
  void finish() override;

 private:
  void on_accept(boost::beast::error_code ec);
  void read_next();
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void write_next();
  void on_write(boost::beast::error_code ec, std::size_t bytes);
  void enqueue(Message message, bool step);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  StreamHub& hub_;
  Metrics& metrics_;
  std::string job_id_;
  boost::beast::flat_buffer read_buffer_;
  struct Queued {
    Message message;
    bool step;
  };
  std::deque<Queued> queue_;  // touched on the strand only
  std::size_t queued_steps_ = 0;
  bool writing_ = false;
  bool finishing_ = false;
  bool closed_ = false;
  bool open_ = false;
  long every_n_steps_ = 1;
  long last_step_sent_ = -1000000000;
  int last_run_ = -1;
  std::function<void()> on_open_;
};

}  // namespace veritas::server

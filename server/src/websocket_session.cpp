#include "websocket_session.hpp"

#include "logger.hpp"
#include "stream_message.hpp"

#include <boost/asio/post.hpp>
#include <nlohmann/json.hpp>

namespace veritas::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;

WebSocketSession::WebSocketSession(beast::tcp_stream stream, StreamHub& hub, Metrics& metrics, std::string job_id)
    : ws_(std::move(stream)), hub_(hub), metrics_(metrics), job_id_(std::move(job_id)) {
  ++metrics_.websocket_clients;
}

WebSocketSession::~WebSocketSession() { --metrics_.websocket_clients; }

void WebSocketSession::run(beast::http::request<beast::http::string_body> request, std::function<void()> on_open) {
  on_open_ = std::move(on_open);
  beast::get_lowest_layer(ws_).expires_never();  // the websocket's own timeouts take over
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(beast::http::field::server, "veritas-server"); }));
  ws_.read_message_max(64 * 1024);
  ws_.async_accept(request, beast::bind_front_handler(&WebSocketSession::on_accept, shared_from_this()));
}

void WebSocketSession::on_accept(beast::error_code ec) {
  if (ec) return;
  open_ = true;
  if (on_open_) on_open_();  // replays stored messages and joins the live feed
  on_open_ = nullptr;
  read_next();
  write_next();
}

void WebSocketSession::read_next() {
  ws_.async_read(read_buffer_, beast::bind_front_handler(&WebSocketSession::on_read, shared_from_this()));
}

void WebSocketSession::on_read(beast::error_code ec, std::size_t) {
  if (ec) {
    closed_ = true;
    hub_.unsubscribe(job_id_, this);
    return;
  }
  const std::string text = beast::buffers_to_string(read_buffer_.data());
  read_buffer_.consume(read_buffer_.size());
  // {"type":"subscribe","every_n_steps":N}: fewer step messages (never more than the job makes).
  const auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object() && j.value("type", "") == "subscribe" && j.contains("every_n_steps") &&
      j["every_n_steps"].is_number_integer() && j["every_n_steps"].get<long>() >= 1 &&
      j["every_n_steps"].get<long>() <= 1000000) {
    every_n_steps_ = j["every_n_steps"].get<long>();
  } else {
    nlohmann::json e = {{"type", "error"},
                        {"message", "expected {\"type\":\"subscribe\",\"every_n_steps\":N} with N in [1, 1000000]"}};
    enqueue(std::make_shared<const std::string>(stream_message_text(e)), false);
  }
  read_next();
}

void WebSocketSession::offer_step(const Message& message, int run, long step) {
  boost::asio::post(ws_.get_executor(), [self = shared_from_this(), message, run, step] {
    if (self->closed_ || self->finishing_) return;
    if (run != self->last_run_) {  // a new run resets the pacing
      self->last_run_ = run;
      self->last_step_sent_ = -1000000000;
    }
    if (step - self->last_step_sent_ < self->every_n_steps_) return;
    self->last_step_sent_ = step;
    self->enqueue(message, true);
  });
}

void WebSocketSession::deliver(const Message& message) {
  boost::asio::post(ws_.get_executor(), [self = shared_from_this(), message] {
    if (!self->closed_) self->enqueue(message, false);
  });
}

void WebSocketSession::finish() {
  boost::asio::post(ws_.get_executor(), [self = shared_from_this()] {
    self->finishing_ = true;
    self->write_next();
  });
}

void WebSocketSession::enqueue(Message message, bool step) {
  if (step && queued_steps_ >= kMaxQueuedSteps) {
    // Drop the oldest queued step (not one being written): the client sees the newest pose.
    for (auto it = queue_.begin() + (writing_ ? 1 : 0); it != queue_.end(); ++it) {
      if (it->step) {
        queue_.erase(it);
        --queued_steps_;
        ++metrics_.stream_messages_dropped;
        break;
      }
    }
  }
  queue_.push_back({std::move(message), step});
  if (step) ++queued_steps_;
  write_next();
}

void WebSocketSession::write_next() {
  if (!open_ || writing_ || closed_) return;
  if (queue_.empty()) {
    if (finishing_) {
      closed_ = true;
      ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](beast::error_code) {});
    }
    return;
  }
  writing_ = true;
  ws_.text(true);
  ws_.async_write(boost::asio::buffer(*queue_.front().message),
                  beast::bind_front_handler(&WebSocketSession::on_write, shared_from_this()));
}

void WebSocketSession::on_write(beast::error_code ec, std::size_t) {
  writing_ = false;
  if (ec) {
    closed_ = true;
    hub_.unsubscribe(job_id_, this);
    return;
  }
  ++metrics_.stream_messages_sent;
  if (queue_.front().step) --queued_steps_;
  queue_.pop_front();
  write_next();
}

}  // namespace veritas::server

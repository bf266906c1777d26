#pragma once
// One HTTP/1.1 connection (Beast's async session): keep-alive, a timeout on every read and write,
// header and body limits (the body limit chosen by route once the header is in), then the route's
// handler, or the WebSocket upgrade on the stream path.
#include "app.hpp"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <array>
#include <memory>
#include <optional>

namespace veritas::server {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(boost::asio::ip::tcp::socket socket, App& app);
  void run();

 private:
  void read_request();
  void on_header(boost::beast::error_code ec, std::size_t bytes);
  void on_read(boost::beast::error_code ec, std::size_t bytes);
  void handle(Request request);
  Response invoke(const Handler& handler, RequestContext& ctx);
  void finish(Response response, const Request& request);
  void send(Response response, bool close);
  void on_write(bool close, boost::beast::error_code ec, std::size_t bytes);
  bool upgrade_stream(Request& request, RequestContext& ctx);
  void linger();
  void linger_more(std::shared_ptr<std::array<char, 65536>> scratch);
  std::size_t lingered_ = 0;

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  App& app_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<Response> response_;
  bool loopback_ = false;
  std::chrono::steady_clock::time_point started_;
  std::string route_ = "unmatched";
  std::string method_;
  std::string request_id_;
  std::string target_path_;
};

/// Accepts connections and starts a session on its own strand for each.
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(boost::asio::io_context& io, boost::asio::ip::tcp::endpoint endpoint, App& app);
  void run();
  void stop();
  unsigned short port() const;

 private:
  void accept();
  boost::asio::io_context& io_;
  boost::asio::ip::tcp::acceptor acceptor_;
  App& app_;
};

}  // namespace veritas::server

// A bare Beast HTTP/1.1 server for the wrk comparison (bench/http_compare.sh, bench/README-server.md):
// it answers every request with one fixed response, the bytes veritas-server answered for a job
// (status line, headers, body), read once from a file. It is what veritas-server would cost with
// nothing but Beast: the same async design (one strand per connection, keep-alive, a timeout on
// every read and write, a fresh parser per request, N io threads on one io_context), without
// routing, authentication, the store, metrics or logging. Not deliberately slow: the answer is
// parsed once and shared, read-only, by every connection.
//
//   bare_http_server --response FILE [--listen 127.0.0.1:0] [--threads 2] [--port-file PATH]
//
// FILE holds a complete HTTP/1.1 response (e.g. `curl -s -i --http1.1 URL > FILE`). The port is
// printed on stdout ("listening on 127.0.0.1:PORT") and written to --port-file when given.
#include <boost/asio/dispatch.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

namespace {

using Response = http::response<http::string_body>;

constexpr auto kReadTimeout = std::chrono::seconds(30);
constexpr auto kWriteTimeout = std::chrono::seconds(60);

/// The stored response, parsed by Beast (so that it is re-serialised per request as a real
/// server's answer would be, with Content-Length from the body).
Response load_response(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string bytes = s.str();
  http::response_parser<http::string_body> parser;
  parser.eager(true);
  parser.body_limit(1u << 30);
  beast::error_code ec;
  parser.put(net::buffer(bytes), ec);
  if (!ec && !parser.is_done()) parser.put_eof(ec);
  if (ec || !parser.is_done()) throw std::runtime_error(path + " is not a complete HTTP response: " + ec.message());
  Response res = parser.release();
  // Kept as received (its Content-Length, header order): answered as is to keep-alive requests;
  // a client asking to close gets a copy marked so.
  if (!res.has_content_length()) res.prepare_payload();
  return res;
}

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, const Response& answer) : stream_(std::move(socket)), answer_(answer) {}

  void run() { net::dispatch(stream_.get_executor(), beast::bind_front_handler(&Session::read, shared_from_this())); }

 private:
  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(8u << 20);
    stream_.expires_after(kReadTimeout);
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&Session::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    if (ec) {  // end of stream, timeout, reset, or an unreadable request: close
      close();
      return;
    }
    const auto& req = parser_->get();
    if (req.keep_alive() && req.version() == answer_.version()) {
      keep_alive_ = true;
      stream_.expires_after(kWriteTimeout);
      http::async_write(stream_, answer_, beast::bind_front_handler(&Session::on_write, shared_from_this()));
    } else {
      keep_alive_ = false;
      own_ = answer_;
      own_->version(req.version());
      own_->keep_alive(false);
      stream_.expires_after(kWriteTimeout);
      http::async_write(stream_, *own_, beast::bind_front_handler(&Session::on_write, shared_from_this()));
    }
  }

  void on_write(beast::error_code ec, std::size_t) {
    own_.reset();
    if (ec || !keep_alive_) {
      close();
      return;
    }
    read();
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  const Response& answer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::optional<Response> own_;
  bool keep_alive_ = true;
};

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  Listener(net::io_context& io, const tcp::endpoint& endpoint, const Response& answer)
      : io_(io), acceptor_(net::make_strand(io)), answer_(answer) {
    acceptor_.open(endpoint.protocol());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind(endpoint);
    acceptor_.listen(net::socket_base::max_listen_connections);
  }
  unsigned short port() const { return acceptor_.local_endpoint().port(); }
  void accept() {
    acceptor_.async_accept(net::make_strand(io_), [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted) return;
      if (!ec) std::make_shared<Session>(std::move(socket), self->answer_)->run();
      self->accept();
    });
  }

 private:
  net::io_context& io_;
  tcp::acceptor acceptor_;
  const Response& answer_;
};

[[noreturn]] void usage(const std::string& why) {
  std::cerr << "bare_http_server: " << why << "\n"
            << "usage: bare_http_server --response FILE [--listen HOST:PORT] [--threads N] [--port-file PATH]\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::string response_file, listen = "127.0.0.1:0", port_file;
  int threads = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " takes a value");
      return argv[++i];
    };
    if (a == "--response") response_file = value();
    else if (a == "--listen") listen = value();
    else if (a == "--threads") threads = std::atoi(value().c_str());
    else if (a == "--port-file") port_file = value();
    else if (a == "--help" || a == "-h") usage("help");
    else usage("unknown argument " + a);
  }
  if (response_file.empty()) usage("--response is required");
  if (threads < 1) usage("--threads takes a positive number");
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) usage("--listen takes HOST:PORT");
  try {
    const Response answer = load_response(response_file);
    net::io_context io(threads);
    const tcp::endpoint endpoint(net::ip::make_address(listen.substr(0, colon)),
                                 static_cast<unsigned short>(std::atoi(listen.c_str() + colon + 1)));
    auto listener = std::make_shared<Listener>(io, endpoint, answer);
    listener->accept();
    const unsigned short port = listener->port();
    if (!port_file.empty()) std::ofstream(port_file) << port << "\n";
    std::cout << "listening on " << listen.substr(0, colon) << ":" << port << " with " << threads << " threads, answer "
              << answer.result_int() << " with " << answer.body().size() << " body bytes" << std::endl;
    net::signal_set signals(io, SIGINT, SIGTERM);
    signals.async_wait([&](beast::error_code, int) { io.stop(); });
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back([&] { io.run(); });
    io.run();
    for (auto& t : pool) t.join();
  } catch (const std::exception& e) {
    std::cerr << "bare_http_server: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

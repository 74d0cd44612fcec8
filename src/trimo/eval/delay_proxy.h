#pragma once

// Boost 1.74's Asio needs <utility> first (see net/connection.h).
#include <utility>
// clang-format off
#include <boost/asio.hpp>
// clang-format on

#include <array>
#include <deque>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "trimo/util/time.h"

namespace trimo {

// Relays bytes between clients and the server on loopback, each chunk
// released after a random delay of up to `jitter_s` (order kept within a
// direction); during a stall (Stall) nothing is released, in either
// direction, and what arrives is held until it ends, as a network that
// stops for a while and then delivers. Runs on `io`'s thread.
class DelayProxy {
 public:
  using tcp = boost::asio::ip::tcp;

  DelayProxy(boost::asio::io_context& io, uint16_t target_port, double jitter_s,
             uint64_t seed)
      : io_(io),
        acceptor_(io,
                  tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0)),
        target_port_(target_port),
        jitter_s_(jitter_s),
        rng_(seed) {
    Accept();
  }
  uint16_t port() const { return acceptor_.local_endpoint().port(); }
  // Holds every byte from `from_ns` (steady clock) for `seconds`.
  void Stall(int64_t from_ns, double seconds) {
    stall_from_ns_ = from_ns;
    stall_until_ns_ = from_ns + SecondsToNanos(seconds);
  }
  void Stop() {
    boost::system::error_code ec;
    acceptor_.close(ec);
    for (auto& l : links_) l->Close();
  }

 private:
  struct Direction {
    tcp::socket* from = nullptr;
    tcp::socket* to = nullptr;
    std::array<char, 65536> buffer{};
    std::deque<std::pair<int64_t, std::string>> queue;
    std::unique_ptr<boost::asio::steady_timer> timer;
    bool writing = false;
    bool eof = false;  // the sender closed
    int64_t last_release = 0;
  };
  struct Link : std::enable_shared_from_this<Link> {
    explicit Link(boost::asio::io_context& io) : a(io), b(io) {}
    tcp::socket a, b;
    Direction up, down;
    bool closed = false;
    void Close() {
      if (closed) return;
      closed = true;
      boost::system::error_code ec;
      a.close(ec);
      b.close(ec);
    }
  };

  void Accept() {
    auto link = std::make_shared<Link>(io_);
    acceptor_.async_accept(link->a, [this, link](boost::system::error_code ec) {
      if (ec) return;
      boost::system::error_code cec;
      link->b.connect(tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"),
                                    target_port_),
                      cec);
      if (!cec) {
        link->a.set_option(tcp::no_delay(true), cec);
        link->b.set_option(tcp::no_delay(true), cec);
        link->up.from = &link->a;
        link->up.to = &link->b;
        link->down.from = &link->b;
        link->down.to = &link->a;
        for (Direction* d : {&link->up, &link->down}) {
          d->timer = std::make_unique<boost::asio::steady_timer>(io_);
          Read(link, *d);
        }
        links_.push_back(link);
      }
      Accept();
    });
  }

  void Read(const std::shared_ptr<Link>& link, Direction& d) {
    d.from->async_read_some(
        boost::asio::buffer(d.buffer),
        [this, link, &d](boost::system::error_code ec, size_t n) {
          if (ec) {
            // The sender is done: what is queued still goes out.
            d.eof = true;
            if (d.queue.empty() && !d.writing) link->Close();
            return;
          }
          std::uniform_real_distribution<double> u(0, jitter_s_);
          const int64_t release = std::max(
              d.last_release, SteadyNowNanos() + SecondsToNanos(u(rng_)));
          d.last_release = release;
          d.queue.emplace_back(release, std::string(d.buffer.data(), n));
          Pump(link, d);
          Read(link, d);
        });
  }

  void Pump(const std::shared_ptr<Link>& link, Direction& d) {
    if (d.writing || d.queue.empty() || link->closed) return;
    d.writing = true;
    d.timer->expires_at(std::chrono::steady_clock::time_point(
        std::chrono::nanoseconds(d.queue.front().first)));
    d.timer->async_wait([this, link, &d](boost::system::error_code ec) {
      if (ec) return;
      // During a stall every chunk waits for its end.
      const int64_t now = SteadyNowNanos();
      if (now >= stall_from_ns_ && now < stall_until_ns_) {
        d.writing = false;
        d.queue.front().first = stall_until_ns_;
        Pump(link, d);
        return;
      }
      boost::asio::async_write(
          *d.to, boost::asio::buffer(d.queue.front().second),
          [this, link, &d](boost::system::error_code wec, size_t) {
            d.writing = false;
            if (wec) return link->Close();
            d.queue.pop_front();
            if (d.queue.empty() && d.eof) return link->Close();
            Pump(link, d);
          });
    });
  }

  boost::asio::io_context& io_;
  tcp::acceptor acceptor_;
  uint16_t target_port_;
  double jitter_s_;
  std::mt19937_64 rng_;
  std::vector<std::shared_ptr<Link>> links_;
  int64_t stall_from_ns_ = 0, stall_until_ns_ = 0;
};

}  // namespace trimo

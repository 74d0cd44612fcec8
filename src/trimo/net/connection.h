#pragma once

// Boost 1.74's Asio uses std::exchange without including <utility> (fixed
// in later Boost); include it first.
#include <utility>
// clang-format off
#include <boost/asio.hpp>
// clang-format on
#include <google/protobuf/arena.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>

#include "trimo/protocol/framing.h"
#include "trimo/protocol/trimo.pb.h"
#include "trimo/util/status.h"

namespace trimo {

// One TCP connection carrying framed Envelopes, on a Boost.Asio io_context.
// Reads run continuously; every decoded message goes to the message
// handler. Writes are queued; a peer that does not read (its queue grows
// past `max_queued_bytes`) is disconnected, so it never holds up anyone
// else. Malformed input closes the connection after an Error message
// naming what was wrong.
//
// All methods must be called on the io_context's thread.
class Connection : public std::enable_shared_from_this<Connection> {
 public:
  using MessageHandler = std::function<void(const wire::Envelope&)>;
  using CloseHandler = std::function<void(const Status& why)>;

  Connection(boost::asio::ip::tcp::socket socket,
             size_t max_queued_bytes = 16u << 20);

  void Start(MessageHandler on_message, CloseHandler on_close);
  // Queues a message; false if the connection is closed or its queue full
  // (then it is being closed).
  bool Send(const wire::Envelope& message);
  // Sends an Error message, then closes once it has been written.
  void Fail(wire::Error::Code code, const std::string& message);
  void Close(const Status& why);
  // Closes once everything queued has been written (at once if nothing
  // is): a peer that ends gets its last messages out.
  void CloseAfterWrites();
  // The largest message read from here on (default
  // kDefaultMaxMessageBytes); a larger one fails the connection.
  void set_max_message_bytes(size_t bytes) {
    decoder_.set_max_message_bytes(bytes);
  }
  bool open() const { return open_; }
  std::string peer() const { return peer_; }

 private:
  void ReadMore();
  void WriteMore();

  boost::asio::ip::tcp::socket socket_;
  size_t max_queued_bytes_;
  FrameDecoder decoder_;
  // Messages are parsed on an arena that is emptied after each read: a body
  // frame's 150 joints cost no allocation of their own.
  std::unique_ptr<char[]> arena_block_;
  std::unique_ptr<google::protobuf::Arena> arena_;
  std::array<uint8_t, size_t{64} * 1024> read_buffer_{};
  std::deque<std::string> write_queue_;
  size_t queued_bytes_ = 0;
  bool writing_ = false;
  bool open_ = true;
  bool close_after_write_ = false;
  Status fail_status_;  // why Fail() was called
  std::string peer_;
  MessageHandler on_message_;
  CloseHandler on_close_;
};

}  // namespace trimo

#include "trimo/net/connection.h"

#include <fmt/format.h>

namespace trimo {

Connection::Connection(boost::asio::ip::tcp::socket socket,
                       size_t max_queued_bytes)
    : socket_(std::move(socket)), max_queued_bytes_(max_queued_bytes) {
  constexpr size_t kArenaBlock = size_t{256} * 1024;
  arena_block_ = std::make_unique<char[]>(kArenaBlock);
  google::protobuf::ArenaOptions options;
  options.initial_block = arena_block_.get();
  options.initial_block_size = kArenaBlock;
  arena_ = std::make_unique<google::protobuf::Arena>(options);
  boost::system::error_code ec;
  socket_.set_option(boost::asio::ip::tcp::no_delay(true), ec);
  const auto endpoint = socket_.remote_endpoint(ec);
  peer_ = ec ? "unknown peer"
             : fmt::format("{}:{}", endpoint.address().to_string(),
                           endpoint.port());
}

void Connection::Start(MessageHandler on_message, CloseHandler on_close) {
  on_message_ = std::move(on_message);
  on_close_ = std::move(on_close);
  ReadMore();
}

void Connection::ReadMore() {
  auto self = shared_from_this();
  socket_.async_read_some(
      boost::asio::buffer(read_buffer_),
      [this, self](boost::system::error_code ec, size_t n) {
        if (!open_) return;
        if (ec) {
          Close(ec == boost::asio::error::eof
                    ? UnavailableError("peer closed the connection")
                    : UnavailableError("read failed: " + ec.message()));
          return;
        }
        decoder_.Feed(std::span<const uint8_t>(read_buffer_.data(), n));
        while (open_) {
          wire::Envelope& message =
              *google::protobuf::Arena::CreateMessage<wire::Envelope>(
                  arena_.get());
          auto next = decoder_.Next(&message);
          if (!next.ok()) {
            const bool oversized =
                next.status().code() == StatusCode::kResourceExhausted;
            Fail(oversized ? wire::Error::OVERSIZED_MESSAGE
                           : wire::Error::MALFORMED_MESSAGE,
                 next.status().message());
            return;
          }
          if (!*next) break;
          if (on_message_) on_message_(message);
        }
        arena_->Reset();
        if (open_ && !close_after_write_) ReadMore();
      });
}

bool Connection::Send(const wire::Envelope& message) {
  if (!open_ || close_after_write_) return false;
  std::string bytes;
  if (!EncodeFrame(message, &bytes).ok()) return false;
  if (queued_bytes_ + bytes.size() > max_queued_bytes_) {
    Close(ResourceExhaustedError(
        fmt::format("{} is not reading: {} bytes queued for it; disconnected",
                    peer_, queued_bytes_)));
    return false;
  }
  queued_bytes_ += bytes.size();
  write_queue_.push_back(std::move(bytes));
  WriteMore();
  return true;
}

void Connection::WriteMore() {
  if (writing_ || write_queue_.empty() || !open_) return;
  writing_ = true;
  auto self = shared_from_this();
  boost::asio::async_write(
      socket_, boost::asio::buffer(write_queue_.front()),
      [this, self](boost::system::error_code ec, size_t) {
        writing_ = false;
        if (!open_) return;
        if (ec) {
          Close(UnavailableError("write failed: " + ec.message()));
          return;
        }
        queued_bytes_ -= write_queue_.front().size();
        write_queue_.pop_front();
        if (write_queue_.empty() && close_after_write_) {
          Close(Status::Ok());
          return;
        }
        WriteMore();
      });
}

void Connection::Fail(wire::Error::Code code, const std::string& message) {
  if (!open_) return;
  wire::Envelope e;
  e.mutable_error()->set_code(code);
  e.mutable_error()->set_message(message);
  Send(e);
  close_after_write_ = true;
  fail_status_ = InvalidArgumentError(message);
  if (!writing_ && write_queue_.empty()) Close(fail_status_);
}

void Connection::CloseAfterWrites() {
  if (!open_) return;
  close_after_write_ = true;
  if (!writing_ && write_queue_.empty()) Close(Status::Ok());
}

void Connection::Close(const Status& why) {
  if (!open_) return;
  open_ = false;
  boost::system::error_code ec;
  socket_.shutdown(boost::asio::ip::tcp::socket::shutdown_both, ec);
  socket_.close(ec);
  const Status reason = why.ok() && !fail_status_.ok() ? fail_status_ : why;
  if (on_close_) on_close_(reason);
}

}  // namespace trimo

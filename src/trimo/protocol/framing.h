#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/util/status.h"

namespace trimo {

// The protocol version this build speaks. A peer with another version is
// refused in the handshake.
inline constexpr uint32_t kProtocolVersion = 1;

// Bytes in the length prefix before every message.
inline constexpr size_t kFrameHeaderBytes = 4;

// Largest message accepted by default: a 512 x 424 depth frame is 434 KB;
// 4 MiB leaves room for any sensor of up to 2 Mpx.
inline constexpr size_t kDefaultMaxMessageBytes = 4u << 20;

// Serializes `message` as one frame: a 4-byte little-endian length and the
// serialized Envelope. Fails if the message is larger than
// `max_message_bytes` or has no kind set.
Status EncodeFrame(const wire::Envelope& message, std::string* out,
                   size_t max_message_bytes = kDefaultMaxMessageBytes);

// The name of the kind of message an Envelope carries ("body_frame"), or
// "empty" if none.
std::string MessageKindName(const wire::Envelope& message);

// Turns a TCP byte stream back into Envelopes. Takes the bytes in whatever
// chunks the socket delivers. The stream is untrusted: a length above the
// maximum, bytes that are not an Envelope, or an Envelope with no kind put
// the decoder in a failed state with an error that says what was wrong and
// at which message; once failed it stays failed (the connection must close,
// since the framing is lost). It never reserves memory for a claimed length:
// it only holds bytes it has been given.
//
// Not thread-safe; one decoder per connection.
class FrameDecoder {
 public:
  explicit FrameDecoder(size_t max_message_bytes = kDefaultMaxMessageBytes)
      : max_message_bytes_(max_message_bytes) {}

  // Appends received bytes.
  void Feed(std::span<const uint8_t> bytes);
  void Feed(const std::string& bytes) {
    Feed(std::span<const uint8_t>(
        reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()));
  }

  // Takes the next complete message into `out`: true if there was one,
  // false if more bytes are needed, an error if the stream is bad.
  StatusOr<bool> Next(wire::Envelope* out);

  // Changes the largest message accepted from here on (a peer may send
  // more once it is known).
  void set_max_message_bytes(size_t max_message_bytes) {
    max_message_bytes_ = max_message_bytes;
  }

  // Bytes received but not yet returned as messages.
  size_t buffered_bytes() const { return buffer_.size() - read_offset_; }
  // Messages returned so far.
  uint64_t messages_decoded() const { return messages_decoded_; }
  bool failed() const { return !error_.ok(); }

 private:
  size_t max_message_bytes_;
  std::vector<uint8_t> buffer_;
  size_t read_offset_ = 0;
  uint64_t messages_decoded_ = 0;
  Status error_;
};

}  // namespace trimo

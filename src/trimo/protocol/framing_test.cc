#include "trimo/protocol/framing.h"

#include <gtest/gtest.h>

#include <random>

namespace trimo {
namespace {

wire::Envelope MakeBodyFrameMessage(uint64_t sequence) {
  wire::Envelope m;
  wire::BodyFrame* f = m.mutable_body_frame();
  f->set_sensor_id(2);
  f->set_sequence(sequence);
  f->set_t_client_ns(1'000'000 * static_cast<int64_t>(sequence));
  wire::Body* b = f->add_bodies();
  b->set_tracking_id(72057594037927936ull + sequence);
  for (int j = 0; j < 25; ++j) {
    wire::Joint* joint = b->add_joints();
    joint->mutable_position()->set_x(0.01 * j);
    joint->mutable_position()->set_z(2.0);
    joint->set_state(wire::TRACKED);
  }
  return m;
}

std::string Bytes(std::initializer_list<int> values) {
  std::string s;
  for (int v : values) s.push_back(static_cast<char>(v));
  return s;
}

TEST(FrameDecoder, RoundTripsAnyChunking) {
  std::string stream;
  for (uint64_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(EncodeFrame(MakeBodyFrameMessage(i), &stream).ok());
  }
  for (size_t chunk = 1; chunk <= stream.size(); chunk += 7) {
    FrameDecoder decoder;
    std::vector<uint64_t> sequences;
    for (size_t at = 0; at < stream.size(); at += chunk) {
      decoder.Feed(stream.substr(at, chunk));
      wire::Envelope m;
      while (true) {
        auto next = decoder.Next(&m);
        ASSERT_TRUE(next.ok()) << next.status().ToString();
        if (!*next) break;
        ASSERT_TRUE(m.has_body_frame());
        sequences.push_back(m.body_frame().sequence());
      }
    }
    EXPECT_EQ(sequences, (std::vector<uint64_t>{0, 1, 2, 3, 4}))
        << "chunk " << chunk;
    EXPECT_EQ(decoder.buffered_bytes(), 0u);
  }
}

TEST(FrameDecoder, PartialMessageWaitsForMore) {
  std::string stream;
  ASSERT_TRUE(EncodeFrame(MakeBodyFrameMessage(9), &stream).ok());
  FrameDecoder decoder;
  decoder.Feed(stream.substr(0, stream.size() - 1));
  wire::Envelope m;
  auto next = decoder.Next(&m);
  ASSERT_TRUE(next.ok());
  EXPECT_FALSE(*next);
  decoder.Feed(stream.substr(stream.size() - 1));
  next = decoder.Next(&m);
  ASSERT_TRUE(next.ok());
  EXPECT_TRUE(*next);
  EXPECT_EQ(m.body_frame().sequence(), 9u);
}

TEST(FrameDecoder, OversizedLengthIsRefusedBeforeItsBytesArrive) {
  FrameDecoder decoder(1000);
  // 0xffffffff claimed, only the header sent: the decoder must fail now and
  // hold no more than the 4 bytes it was given.
  decoder.Feed(Bytes({0xff, 0xff, 0xff, 0xff}));
  EXPECT_EQ(decoder.buffered_bytes(), 4u);
  wire::Envelope m;
  auto next = decoder.Next(&m);
  ASSERT_FALSE(next.ok());
  EXPECT_EQ(next.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(next.status().message().find("4294967295"), std::string::npos)
      << next.status().message();
  EXPECT_NE(next.status().message().find("1000"), std::string::npos);
  // Failure is sticky: later bytes cannot resynchronize a lost framing.
  std::string good;
  ASSERT_TRUE(EncodeFrame(MakeBodyFrameMessage(1), &good).ok());
  decoder.Feed(good);
  EXPECT_FALSE(decoder.Next(&m).ok());
}

TEST(FrameDecoder, LimitRaisedOnceThePeerIsKnown) {
  // A server reads a handshake under a small limit, then the sensor's
  // frames under the usual one.
  std::string first, second;
  ASSERT_TRUE(EncodeFrame(MakeBodyFrameMessage(1), &first).ok());
  FrameDecoder decoder(first.size() - kFrameHeaderBytes);
  decoder.Feed(first);
  wire::Envelope m;
  ASSERT_TRUE(decoder.Next(&m).ok());
  decoder.set_max_message_bytes(100);
  decoder.Feed(first);
  auto refused = decoder.Next(&m);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kResourceExhausted);

  FrameDecoder raised(100);
  raised.set_max_message_bytes(kDefaultMaxMessageBytes);
  raised.Feed(first);
  auto next = raised.Next(&m);
  ASSERT_TRUE(next.ok());
  EXPECT_TRUE(*next);
}

TEST(FrameDecoder, GarbageIsMalformed) {
  FrameDecoder decoder;
  // Length 3, then bytes that are an invalid protobuf (field 0, wire type 7).
  decoder.Feed(Bytes({3, 0, 0, 0, 0x07, 0xff, 0xff}));
  wire::Envelope m;
  auto next = decoder.Next(&m);
  ASSERT_FALSE(next.ok());
  EXPECT_EQ(next.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(next.status().message().find("message #1"), std::string::npos);
  EXPECT_NE(next.status().message().find("not a valid"), std::string::npos);
}

TEST(FrameDecoder, ZeroLengthAndUnknownKindAreErrors) {
  {
    FrameDecoder decoder;
    decoder.Feed(Bytes({0, 0, 0, 0}));
    wire::Envelope m;
    auto next = decoder.Next(&m);
    ASSERT_FALSE(next.ok());
    EXPECT_NE(next.status().message().find("empty"), std::string::npos);
  }
  {
    // A well-formed protobuf with only an unknown field 99 (varint 1).
    FrameDecoder decoder;
    decoder.Feed(Bytes({3, 0, 0, 0, 0x98, 0x06, 0x01}));
    wire::Envelope m;
    auto next = decoder.Next(&m);
    ASSERT_FALSE(next.ok());
    EXPECT_NE(next.status().message().find("no known message kind"),
              std::string::npos)
        << next.status().message();
  }
}

TEST(FrameDecoder, ErrorNamesTheMessageIndex) {
  std::string stream;
  ASSERT_TRUE(EncodeFrame(MakeBodyFrameMessage(0), &stream).ok());
  ASSERT_TRUE(EncodeFrame(MakeBodyFrameMessage(1), &stream).ok());
  stream += Bytes({2, 0, 0, 0, 0x07, 0x07});
  FrameDecoder decoder;
  decoder.Feed(stream);
  wire::Envelope m;
  EXPECT_TRUE(*decoder.Next(&m));
  EXPECT_TRUE(*decoder.Next(&m));
  auto next = decoder.Next(&m);
  ASSERT_FALSE(next.ok());
  EXPECT_NE(next.status().message().find("message #3"), std::string::npos)
      << next.status().message();
}

TEST(FrameDecoder, RandomBytesNeverCrash) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  for (int trial = 0; trial < 2000; ++trial) {
    FrameDecoder decoder(4096);
    std::string junk(static_cast<size_t>(1 + trial % 300), '\0');
    for (char& c : junk) c = static_cast<char>(byte(rng));
    decoder.Feed(junk);
    wire::Envelope m;
    for (int i = 0; i < 100; ++i) {
      auto next = decoder.Next(&m);
      if (!next.ok() || !*next) break;
    }
    EXPECT_LE(decoder.buffered_bytes(), junk.size());
  }
}

TEST(EncodeFrame, RefusesEmptyAndOversized) {
  std::string out;
  EXPECT_FALSE(EncodeFrame(wire::Envelope(), &out).ok());
  wire::Envelope depth;
  depth.mutable_depth_frame()->set_depth_mm(std::string(5000, 'x'));
  const Status s = EncodeFrame(depth, &out, 1000);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("depth_frame"), std::string::npos) << s.message();
  EXPECT_TRUE(out.empty());
}

TEST(EncodeFrame, LengthPrefixIsLittleEndian) {
  wire::Envelope m;
  m.mutable_heartbeat()->set_t_sender_ns(1);
  std::string out;
  ASSERT_TRUE(EncodeFrame(m, &out).ok());
  ASSERT_GE(out.size(), 4u);
  const size_t body = out.size() - 4;
  EXPECT_EQ(static_cast<uint8_t>(out[0]), body & 0xff);
  EXPECT_EQ(out[1], 0);
  EXPECT_EQ(MessageKindName(m), "heartbeat");
}

}  // namespace
}  // namespace trimo

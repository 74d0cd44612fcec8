#include "trimo/formats/recording.h"

#include <fmt/format.h>

#include <algorithm>
#include <boost/crc.hpp>
#include <cstring>
#include <fstream>
#include <iterator>

#include "trimo/protocol/framing.h"
#include "trimo/util/file_check.h"
#include "trimo/util/time.h"
#include "trimo/util/version.h"

namespace trimo {
namespace {

uint32_t Crc32(const std::string& bytes) {
  boost::crc_32_type crc;
  crc.process_bytes(bytes.data(), bytes.size());
  return crc.checksum();
}

void PutLittleEndian32(uint32_t v, char* out) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

uint32_t GetLittleEndian32(const char* p) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    v |= static_cast<uint32_t>(static_cast<uint8_t>(p[i])) << (8 * i);
  }
  return v;
}

}  // namespace

StatusOr<std::unique_ptr<RecordingWriter>> RecordingWriter::Create(
    const std::filesystem::path& path, const std::string& description,
    bool overwrite, int64_t created_unix_ns) {
  std::error_code ec;
  if (!overwrite && std::filesystem::exists(path, ec)) {
    return AlreadyExistsError(fmt::format(
        "recording {} already exists; choose another name or remove it",
        path.string()));
  }
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) {
    return PermissionDeniedError(fmt::format(
        "cannot create recording {}: {}", path.string(), std::strerror(errno)));
  }
  std::unique_ptr<RecordingWriter> writer(new RecordingWriter(file, path));
  if (std::fwrite(kRecordingMagic, 1, kRecordingMagicBytes, file) !=
      kRecordingMagicBytes) {
    return DataLossError("cannot write to " + path.string());
  }
  wire::RecordEntry entry;
  wire::RecordingHeader* header = entry.mutable_header();
  header->set_format_version(kRecordingFormatVersion);
  header->set_trimo_version(TrimoVersion());
  header->set_created_unix_ns(created_unix_ns < 0 ? WallNowNanos()
                                                  : created_unix_ns);
  header->set_description(description);
  TRIMO_RETURN_IF_ERROR(writer->WriteEntry(entry));
  writer->records_written_ = 0;
  writer->bytes_written_ += kRecordingMagicBytes;
  return writer;
}

RecordingWriter::~RecordingWriter() { (void)Close(); }

Status RecordingWriter::Append(int64_t t_server_ns, uint32_t sensor_id,
                               const wire::Envelope& message) {
  wire::RecordEntry entry;
  entry.set_t_server_ns(t_server_ns);
  entry.set_sensor_id(sensor_id);
  *entry.mutable_message() = message;
  return WriteEntry(entry);
}

Status RecordingWriter::WriteEntry(const wire::RecordEntry& entry) {
  if (file_ == nullptr) {
    return FailedPreconditionError("recording " + path_.string() +
                                   " is closed");
  }
  std::string payload;
  if (!entry.SerializeToString(&payload)) {
    return InternalError("cannot serialize a record");
  }
  if (payload.size() > kMaxRecordBytes) {
    return ResourceExhaustedError(
        fmt::format("record of {} bytes exceeds the recording maximum of {}",
                    payload.size(), kMaxRecordBytes));
  }
  char head[8];
  PutLittleEndian32(static_cast<uint32_t>(payload.size()), head);
  PutLittleEndian32(Crc32(payload), head + 4);
  if (std::fwrite(head, 1, sizeof(head), file_) != sizeof(head) ||
      std::fwrite(payload.data(), 1, payload.size(), file_) != payload.size() ||
      std::fflush(file_) != 0) {
    return DataLossError(fmt::format("cannot write to {}: {}", path_.string(),
                                     std::strerror(errno)));
  }
  ++records_written_;
  bytes_written_ += sizeof(head) + payload.size();
  return Status::Ok();
}

Status RecordingWriter::Close() {
  if (file_ == nullptr) return Status::Ok();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) {
    return DataLossError("cannot close recording " + path_.string());
  }
  return Status::Ok();
}

bool LooksLikeRecording(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[kRecordingMagicBytes] = {};
  in.read(magic, kRecordingMagicBytes);
  return in.gcount() == static_cast<std::streamsize>(kRecordingMagicBytes) &&
         std::memcmp(magic, kRecordingMagic, kRecordingMagicBytes) == 0;
}

StatusOr<RecordingContents> ReadRecording(const std::filesystem::path& path) {
  TRIMO_RETURN_IF_ERROR(CheckRegularFile(path));
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    return NotFoundError("cannot open recording " + path.string());
  }
  const std::string bytes((std::istreambuf_iterator<char>(in)),
                          std::istreambuf_iterator<char>());
  if (bytes.size() < kRecordingMagicBytes ||
      std::memcmp(bytes.data(), kRecordingMagic, kRecordingMagicBytes) != 0) {
    return InvalidArgumentError(
        path.string() + " is not a trimo recording (no TRIMOREC magic)");
  }
  RecordingContents contents;
  size_t at = kRecordingMagicBytes;
  uint64_t index = 0;
  bool have_header = false;
  while (at < bytes.size()) {
    const size_t left = bytes.size() - at;
    if (left < 8) {
      contents.tail_problem = fmt::format(
          "record {} at byte {} cut inside its 8-byte head ({} bytes left)",
          index, at, left);
      break;
    }
    const uint32_t length = GetLittleEndian32(bytes.data() + at);
    const uint32_t crc = GetLittleEndian32(bytes.data() + at + 4);
    if (length > kMaxRecordBytes) {
      contents.tail_problem = fmt::format(
          "record {} at byte {} claims {} bytes, more than the maximum {}",
          index, at, length, kMaxRecordBytes);
      break;
    }
    if (left - 8 < length) {
      contents.tail_problem =
          fmt::format("record {} at byte {} cut: {} of its {} bytes present",
                      index, at, left - 8, length);
      break;
    }
    const std::string payload = bytes.substr(at + 8, length);
    if (Crc32(payload) != crc) {
      contents.tail_problem =
          fmt::format("record {} at byte {} fails its checksum", index, at);
      break;
    }
    wire::RecordEntry entry;
    if (!entry.ParseFromString(payload)) {
      contents.tail_problem = fmt::format(
          "record {} at byte {} is not a valid RecordEntry", index, at);
      break;
    }
    if (entry.has_header()) {
      if (!have_header) contents.header = entry.header();
      have_header = true;
    } else {
      contents.entries.push_back(std::move(entry));
    }
    at += 8 + length;
    ++index;
  }
  contents.tail_bytes = bytes.size() - at;
  if (!have_header && contents.tail_problem.empty()) {
    contents.tail_problem = "recording has no header record";
  }
  return contents;
}

RecordingSummary Summarize(const RecordingContents& contents) {
  RecordingSummary s;
  s.records = contents.entries.size();
  bool first = true;
  for (const wire::RecordEntry& e : contents.entries) {
    if (e.has_ground_truth()) ++s.ground_truth_frames;
    if (e.has_sensor_truth()) ++s.sensor_truths;
    if (e.has_world_frame()) {
      s.world_frame = e.world_frame().frame();
      s.world_frame_description = e.world_frame().description();
    }
    if (e.has_fused()) ++s.messages_by_kind["fused_frame"];
    if (!e.has_message()) continue;
    const wire::Envelope& m = e.message();
    ++s.messages_by_kind[MessageKindName(m)];
    if (first) {
      s.first_t_server_ns = s.last_t_server_ns = e.t_server_ns();
      first = false;
    }
    s.first_t_server_ns = std::min(s.first_t_server_ns, e.t_server_ns());
    s.last_t_server_ns = std::max(s.last_t_server_ns, e.t_server_ns());
    if (m.has_body_frame()) {
      ++s.body_frames_by_sensor[m.body_frame().sensor_id()];
      if (m.body_frame().has_simulated_truth()) ++s.body_frames_with_truth;
      s.max_bodies_in_frame =
          std::max(s.max_bodies_in_frame,
                   static_cast<uint32_t>(m.body_frame().bodies_size()));
    } else if (m.has_depth_frame()) {
      ++s.depth_frames_by_sensor[m.depth_frame().sensor_id()];
    }
  }
  if (s.world_frame.empty() && s.sensor_truths > 0) {
    s.world_frame = std::string(kSimulatorWorldFrame);
    s.world_frame_description = kSimulatorWorldFrameDescription;
  }
  s.duration_s = NanosToSeconds(s.last_t_server_ns - s.first_t_server_ns);
  if (!s.body_frames_by_sensor.empty() && s.duration_s > 0) {
    uint64_t total = 0;
    for (const auto& [id, n] : s.body_frames_by_sensor) total += n;
    const double per_sensor =
        static_cast<double>(total) /
        static_cast<double>(s.body_frames_by_sensor.size());
    s.body_frame_rate_hz = (per_sensor - 1) / s.duration_s;
  }
  return s;
}

}  // namespace trimo

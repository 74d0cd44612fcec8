#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "trimo/protocol/trimo.pb.h"
#include "trimo/util/status.h"

namespace trimo {

// A recording is everything a session received, in arrival order, so a
// session can be fused again later with other settings.
//
// File layout: the 8 bytes "TRIMOREC", then records. Each record is a
// 4-byte little-endian payload length, the 4-byte little-endian CRC-32 of
// the payload, and the payload: a serialized wire::RecordEntry. The first
// record holds a RecordingHeader. Records are appended and flushed one by
// one, so after a crash every record but possibly a torn last one is intact.
inline constexpr char kRecordingMagic[] = "TRIMOREC";
inline constexpr size_t kRecordingMagicBytes = 8;
inline constexpr uint32_t kRecordingFormatVersion = 1;
// A record above this size is corruption, not data.
inline constexpr uint32_t kMaxRecordBytes = 64u << 20;
// WorldFrameRecord::frame of the simulated sensors' true poses.
inline constexpr char kSimulatorWorldFrame[] = "simulator";
inline constexpr char kSimulatorWorldFrameDescription[] =
    "the simulated room's (the sensors' true poses): y up, the floor at "
    "y = 0, the origin and axes on the floor marks";

// Appends records to a new recording file. Not thread-safe: the server
// owns one writer and calls it from one thread.
class RecordingWriter {
 public:
  // Creates `path` (fails if it exists and `overwrite` is false) and writes
  // the magic and the header record, stamped `created_unix_ns` (or now, if
  // negative; a simulation passes 0 so the same seed gives the same bytes).
  static StatusOr<std::unique_ptr<RecordingWriter>> Create(
      const std::filesystem::path& path, const std::string& description,
      bool overwrite = false, int64_t created_unix_ns = -1);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Appends one message received from `sensor_id` at `t_server_ns`, and
  // flushes it to the operating system.
  Status Append(int64_t t_server_ns, uint32_t sensor_id,
                const wire::Envelope& message);
  // Appends any record (ground truth, for instance).
  Status AppendEntry(const wire::RecordEntry& entry) {
    return WriteEntry(entry);
  }
  Status Close();
  uint64_t bytes_written() const { return bytes_written_; }

  uint64_t records_written() const { return records_written_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  RecordingWriter(std::FILE* file, std::filesystem::path path)
      : file_(file), path_(std::move(path)) {}
  Status WriteEntry(const wire::RecordEntry& entry);

  std::FILE* file_;
  std::filesystem::path path_;
  uint64_t records_written_ = 0;
  uint64_t bytes_written_ = 0;
};

// What reading a recording gave: every intact record, and whether (and
// why) reading stopped before the end of the file.
struct RecordingContents {
  wire::RecordingHeader header;
  std::vector<wire::RecordEntry> entries;  // header record excluded
  // Empty if the file ended cleanly after its last record; otherwise what
  // was found after the last intact record ("last record cut: ...").
  std::string tail_problem;
  uint64_t tail_bytes = 0;  // bytes after the last intact record
};

// Reads a whole recording. Fails only if the file cannot be opened or is
// not a recording; a cut or corrupt tail is reported in tail_problem.
StatusOr<RecordingContents> ReadRecording(const std::filesystem::path& path);

// True if the file starts with the recording magic.
bool LooksLikeRecording(const std::filesystem::path& path);

// Counts for `trimo info`.
struct RecordingSummary {
  uint64_t records = 0;
  std::map<std::string, uint64_t> messages_by_kind;
  std::map<uint32_t, uint64_t> body_frames_by_sensor;
  std::map<uint32_t, uint64_t> depth_frames_by_sensor;
  uint32_t max_bodies_in_frame = 0;
  int64_t first_t_server_ns = 0;
  int64_t last_t_server_ns = 0;
  double duration_s = 0;
  double body_frame_rate_hz = 0;  // per sensor, averaged
  uint64_t ground_truth_frames = 0;
  uint64_t sensor_truths = 0;
  // Body frames that carry the people's truth at their capture instant
  // (a live session of simulated clients).
  uint64_t body_frames_with_truth = 0;
  // The world frame of the last recorded poses (WorldFrameRecord), or,
  // without one, "simulator" where the sensors' true poses are recorded;
  // empty: not known.
  std::string world_frame;
  std::string world_frame_description;
};
RecordingSummary Summarize(const RecordingContents& contents);

}  // namespace trimo

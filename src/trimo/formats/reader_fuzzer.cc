// libFuzzer target: arbitrary bytes as each file format trimo reads. The
// first byte picks the format (see kFormats); the rest is the file. Any
// crash, hang, leak or undefined behaviour is a bug; an error naming the
// problem is the expected outcome. The corpus in fuzz/corpus/readers
// starts from one small valid file of each format.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "trimo/calib/calibration_file.h"
#include "trimo/formats/asf_amc.h"
#include "trimo/formats/body_csv.h"
#include "trimo/formats/bvh.h"
#include "trimo/formats/c3d.h"
#include "trimo/formats/k4abt_json.h"
#include "trimo/formats/keraal.h"
#include "trimo/formats/ntu_skeleton.h"
#include "trimo/formats/one_bone_asf.h"
#include "trimo/formats/recording.h"
#include "trimo/formats/text_file.h"
#include "trimo/formats/trc.h"
#include "trimo/sim/scenario.h"

namespace trimo {
namespace {

// Readers that take a path get the bytes through a file of this process's
// own.
std::filesystem::path WriteScratch(const std::string& bytes,
                                   const char* extension) {
  auto path = std::filesystem::temp_directory_path() /
              ("trimo_reader_fuzzer_" + std::to_string(getpid()) + extension);
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

enum Format : uint8_t {
  kBvh,
  kAsf,
  kAmc,
  kNtu,
  kTrc,
  kC3d,
  kScenario,
  kCalibration,
  kRecording,
  kRig,
  kK4abtJson,
  kBodyCsv,
  kKeraalKinect,
  kKeraalMarkers,
  kFormats
};

}  // namespace
}  // namespace trimo

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace trimo;
  if (size == 0) return 0;
  const auto format = static_cast<Format>(data[0] % kFormats);
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (format) {
    case kBvh: {
      auto bvh = ParseBvh(TextFile::FromString("f.bvh", bytes));
      if (bvh.ok()) (void)BvhToMotion(*bvh, "f.bvh");
      break;
    }
    case kAsf:
      (void)ParseAsf(TextFile::FromString("f.asf", bytes));
      break;
    case kAmc: {
      static const auto asf =
          ParseAsf(TextFile::FromString("t.asf", testing::kOneBoneAsf));
      auto amc = ParseAmc(TextFile::FromString("f.amc", bytes), *asf);
      if (amc.ok())
        for (const AmcFrame& f : amc->frames) (void)AsfPointPositions(*asf, f);
      break;
    }
    case kNtu:
      (void)ParseNtuSkeleton(TextFile::FromString("f.skeleton", bytes),
                             SensorId{1});
      break;
    case kTrc:
      (void)ParseTrc(TextFile::FromString("f.trc", bytes));
      break;
    case kC3d: {
      auto c3d = ParseC3d(bytes, "f.c3d");
      if (c3d.ok()) (void)C3dToMotion(*c3d, "f.c3d");
      break;
    }
    case kScenario:
      (void)ParseScenario(bytes, "f.json");
      break;
    case kCalibration: {
      const auto path = WriteScratch(bytes, ".json");
      (void)ReadCalibrationFile(path);
      std::filesystem::remove(path);
      break;
    }
    case kRecording: {
      const auto path = WriteScratch(bytes, ".trec");
      (void)ReadRecording(path);
      std::filesystem::remove(path);
      break;
    }
    case kRig: {
      const auto path = WriteScratch(bytes, ".json");
      (void)LoadRig(path.string());
      std::filesystem::remove(path);
      break;
    }
    case kK4abtJson:
      (void)ParseK4abtJson(bytes, "f.json", SensorId{1});
      break;
    case kBodyCsv:
      (void)ParseBodyCsv(TextFile::FromString("f.csv", bytes), {}, SensorId{1});
      break;
    case kKeraalKinect:
      (void)ParseKeraalKinect(TextFile::FromString("k.txt", bytes));
      break;
    case kKeraalMarkers:
      (void)ParseKeraalMarkers(TextFile::FromString("m.txt", bytes));
      break;
    case kFormats:
      break;
  }
  return 0;
}

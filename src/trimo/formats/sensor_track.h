#pragma once

#include <string>
#include <vector>

#include "trimo/skeleton/body_frame.h"

namespace trimo {

// One sensor's body frames as a body tracker's own file holds them (an
// Azure Kinect JSON, an NTU RGB+D .skeleton, a CSV), in Kinect v2 camera
// space and joints, time-stamped by the file's own clock.
struct SensorTrack {
  std::string format;  // "k4abt_json", "ntu_skeleton", "csv"
  std::string model;   // "azure_kinect", "kinect_v2", "unknown"
  // What names the recording device where the file says (the Azure
  // Kinect's source recording), so that two files of one device are
  // caught; empty if the file does not say.
  std::string device;
  std::vector<BodyFrame> frames;  // in capture order, t_client_ns rising
};

}  // namespace trimo

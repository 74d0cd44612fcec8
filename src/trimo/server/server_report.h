#pragma once

#include <nlohmann/json.hpp>

#include "trimo/server/capture_server.h"

namespace trimo {

// One client's report as JSON (`trimo server --json`, the demo's summary):
// its peer, name, sensor, frame counts, clock and why it closed.
nlohmann::json ClientReportJson(const ClientReport& r);

// The whole server as JSON: every sensor's report, the refused peers, the
// peer counters, fused frames and the latency quantiles.
nlohmann::json ServerReportJson(const CaptureServer& server);

}  // namespace trimo

#include "trimo/server/server_report.h"

namespace trimo {

// The report's fields under their own names; nlohmann writes the function.
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ClientReport, peer, name, sensor_id,
                                   body_frames, depth_frames, clock_offset_s,
                                   clock_drift, sync_bound_s, wand_observations,
                                   wand_found, wand_input, dropped_frames,
                                   untimely_frames, backwards_frames,
                                   rate_limited_frames, pose_source,
                                   closed_because)

nlohmann::json ClientReportJson(const ClientReport& r) { return r; }

nlohmann::json ServerReportJson(const CaptureServer& server) {
  nlohmann::json j;
  j["port"] = server.port();
  j["clients"] = nlohmann::json::array();
  for (const auto& [key, r] : server.Reports())
    j["clients"].push_back(ClientReportJson(r));
  j["refused"] = nlohmann::json::array();
  for (const ClientReport& r : server.refused_peers())
    j["refused"].push_back(
        {{"peer", r.peer}, {"closed_because", r.closed_because}});
  const PeerCounters& pc = server.peer_counters();
  j["peers"] = {{"connections", pc.connections},
                {"wrong_tokens", pc.wrong_tokens},
                {"pending_evicted", pc.pending_evicted},
                {"replaced", pc.replaced},
                {"accept_errors", pc.accept_errors}};
  j["fused_frames"] = server.fused_frames();
  auto p99 = [](const LogHistogram& h) { return h.Quantile(0.99); };
  j["latency_p99_s"] = {
      {"arrival_to_handoff", p99(server.latency().arrival_to_handoff_s)},
      {"arrival_to_fused", p99(server.latency().arrival_to_fused_s)},
      {"capture_to_fused", p99(server.latency().capture_to_fused_s)}};
  return j;
}

}  // namespace trimo

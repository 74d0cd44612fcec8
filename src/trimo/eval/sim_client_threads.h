#pragma once

#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "trimo/client/sources.h"
#include "trimo/server/capture_server.h"
#include "trimo/util/status.h"

namespace trimo {

// A capture server for such clients: on loopback, on a port the system
// picks, wanting `token`, fusing nothing (what these evaluations measure
// happens before fusion).
inline CaptureServerOptions LoopbackServerOptions(const std::string& token) {
  CaptureServerOptions o;
  o.bind_address = "127.0.0.1";
  o.port = 0;
  o.token = token;
  o.fuse = false;
  return o;
}

// Simulated sensor clients of a server on loopback, one thread each, for
// the evaluations that run a live session in one process: each runs its
// SimSource through RunClient (no reconnection) until the source is done
// or the server ends the session.
class SimClientThreads {
 public:
  SimClientThreads(uint16_t port, const std::string& token,
                   std::vector<SimSourceOptions> sources)
      : results_(sources.size(), Status::Ok()) {
    threads_.reserve(sources.size());
    for (size_t i = 0; i < sources.size(); ++i) {
      threads_.emplace_back([this, i, port, token, sim = sources[i]]() {
        auto source = SimSource::Create(sim);
        if (!source.ok()) {
          results_[i] = source.status();
          return;
        }
        ClientOptions co;
        co.port = port;
        co.token = token;
        co.reconnect = false;
        auto r = RunClient(co, **source);
        if (!r.ok()) results_[i] = r.status();
      });
    }
  }
  ~SimClientThreads() { (void)Join(); }
  SimClientThreads(const SimClientThreads&) = delete;
  SimClientThreads& operator=(const SimClientThreads&) = delete;

  // Waits for every client; the first one's error, if any failed.
  Status Join() {
    for (std::thread& t : threads_)
      if (t.joinable()) t.join();
    for (const Status& s : results_) TRIMO_RETURN_IF_ERROR(s);
    return Status::Ok();
  }

 private:
  std::vector<Status> results_;
  std::vector<std::thread> threads_;
};

}  // namespace trimo

// Faults injected into real processes on loopback: the `trimo` executable
// itself as server and clients, killed, stalled, flooded and fooled, and
// what each fault cost: frames a healthy client sent against those the
// server recorded, fused frames, the server's peak memory, and how long a
// client took to stream again.

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <thread>
#include <utility>

#include "trimo/eval/delay_proxy.h"
#include "trimo/eval/evals.h"
#include "trimo/formats/recording.h"
#include "trimo/protocol/framing.h"
#include "trimo/util/exec_args.h"
#include "trimo/util/time.h"

namespace trimo {
namespace {

constexpr const char* kToken = "faults-eval-token";

// A `trimo` process: stdout and stderr to files of its own. One still
// running when its Child goes (a row that failed half-way) is killed.
struct Child {
  Child() = default;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  Child(Child&& o) noexcept
      : pid(std::exchange(o.pid, -1)),
        out(std::move(o.out)),
        err(std::move(o.err)) {}
  Child& operator=(Child&& o) noexcept {
    if (this != &o) {
      Reap();
      pid = std::exchange(o.pid, -1);
      out = std::move(o.out);
      err = std::move(o.err);
    }
    return *this;
  }
  ~Child() { Reap(); }
  void Reap() {
    if (pid <= 0) return;
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    pid = -1;
  }

  pid_t pid = -1;
  std::string out, err;
};

// Starts this executable with `args`, the token in its environment, and
// at most `max_files` descriptors if set.
StatusOr<Child> Start(const std::vector<std::string>& args,
                      const std::string& stem, int max_files = 0) {
  Child c;
  c.out = stem + ".out";
  c.err = stem + ".err";
  std::vector<std::string> env_strings = EnvironmentWith("TRIMO_TOKEN", kToken);
  std::vector<std::string> all = {"trimo"};
  all.insert(all.end(), args.begin(), args.end());
  const std::vector<char*> env = ExecArray(env_strings);
  const std::vector<char*> argv = ExecArray(all);
  if (max_files == 0) {
    // posix_spawn shares no pages with this process (vfork): the child's
    // peak memory (wait4) is its own.
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, c.out.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, c.err.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr,
                               argv.data(), env.data());
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return UnavailableError("cannot start a trimo process");
    c.pid = pid;
    return c;
  }
  // A limit on descriptors needs fork: everything the child needs is made
  // before it, and after it only async-signal-safe calls.
  const int out = ::open(c.out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = ::open(c.err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (out < 0 || err < 0) return UnavailableError("cannot write " + stem);
  const pid_t pid = fork();
  if (pid == 0) {
    if (max_files > 0) {
      const rlimit limit{static_cast<rlim_t>(max_files),
                         static_cast<rlim_t>(max_files)};
      setrlimit(RLIMIT_NOFILE, &limit);
    }
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    execve("/proc/self/exe", argv.data(), env.data());
    _exit(127);
  }
  ::close(out);
  ::close(err);
  if (pid < 0) return UnavailableError("cannot start a trimo process");
  c.pid = pid;
  return c;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A process's peak resident memory so far, MiB (VmHWM; 0 once it has
// ended).
double PeakRssMib(pid_t pid) {
  std::ifstream in(fmt::format("/proc/{}/status", pid));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stod(line.substr(6)) / 1024;
  return 0;
}

// Waits up to `seconds` for the child to end; its exit code, or -1 (then
// it is killed).
// `peak_mib`, if given, gets the child's peak resident memory.
int Wait(Child& c, double seconds, double* peak_mib = nullptr) {
  const int64_t until = SteadyNowNanos() + SecondsToNanos(seconds);
  while (c.pid > 0) {
    int status = 0;
    // VmHWM, sampled while it runs (wait4's ru_maxrss would count this
    // process's pages the child had before its exec).
    if (peak_mib) *peak_mib = std::max(*peak_mib, PeakRssMib(c.pid));
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r == c.pid) {
      c.pid = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (SteadyNowNanos() > until) {
      kill(c.pid, SIGKILL);
      waitpid(c.pid, &status, 0);
      c.pid = -1;
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return -1;
}

void Sleep(double seconds) {
  std::this_thread::sleep_for(
      std::chrono::nanoseconds(SecondsToNanos(seconds)));
}

// A server of its own, on `port` (0: any); waits until it listens.
struct Server {
  Child child;
  uint16_t port = 0;
  std::string record;
};

StatusOr<Server> StartServer(const std::string& dir, const std::string& name,
                             uint16_t port, int max_files = 0,
                             const std::vector<std::string>& extra = {}) {
  Server s;
  s.record = dir + "/" + name + ".trec";
  std::vector<std::string> args = {"server", "--port",    std::to_string(port),
                                   "--bind", "127.0.0.1", "--record",
                                   s.record, "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  TRIMO_ASSIGN_OR_RETURN(s.child, Start(args, dir + "/" + name, max_files));
  for (int i = 0; i < 200; ++i) {
    const std::string err = ReadAll(s.child.err);
    const auto at = err.find("listening on 127.0.0.1:");
    if (at != std::string::npos) {
      s.port = static_cast<uint16_t>(std::stoi(err.substr(at + 23)));
      return s;
    }
    Sleep(0.05);
  }
  Wait(s.child, 0);
  return UnavailableError("the server did not start: " + ReadAll(s.child.err));
}

// Ends the server cleanly (SIGINT) and returns its JSON report.
StatusOr<nlohmann::json> StopServer(Server& s) {
  kill(s.child.pid, SIGINT);
  if (Wait(s.child, 20) != 0)
    return UnavailableError("the server did not end cleanly: " +
                            ReadAll(s.child.err));
  try {
    return nlohmann::json::parse(ReadAll(s.child.out));
  } catch (const std::exception& e) {
    return UnavailableError(std::string("server report: ") + e.what());
  }
}

StatusOr<Child> StartClient(const std::string& dir, const std::string& name,
                            uint16_t port, int sensor, double seconds) {
  return Start(
      {"client", "--server", fmt::format("127.0.0.1:{}", port), "--rig",
       "thesis4", "--sensor", std::to_string(sensor), "--seconds",
       fmt::format("{:.1f}", seconds), "--connect-timeout", "20", "--json"},
      dir + "/" + name);
}

// A client's frames sent (its --json summary) once it has ended.
StatusOr<nlohmann::json> ClientSummary(Child& c, double wait_s) {
  const int rc = Wait(c, wait_s);
  if (rc != 0)
    return UnavailableError(
        fmt::format("a client ended with {}: {}", rc, ReadAll(c.err)));
  try {
    return nlohmann::json::parse(ReadAll(c.out));
  } catch (const std::exception& e) {
    return UnavailableError(std::string("client summary: ") + e.what());
  }
}

// A recording's body frames per sensor, with their arrival times.
struct Recorded {
  std::map<uint32_t, std::vector<int64_t>> body_frames;  // sensor -> t_server
  uint64_t fused = 0;
  int64_t last_entry_ns = 0;
  std::string tail_problem;
};

StatusOr<Recorded> ReadRecorded(const std::string& path) {
  TRIMO_ASSIGN_OR_RETURN(RecordingContents c, ReadRecording(path));
  Recorded r;
  r.tail_problem = c.tail_problem;
  for (const wire::RecordEntry& e : c.entries) {
    r.last_entry_ns = std::max(r.last_entry_ns, e.t_server_ns());
    if (e.has_fused()) ++r.fused;
    if (e.has_message() && e.message().has_body_frame())
      r.body_frames[e.sensor_id()].push_back(e.t_server_ns());
  }
  return r;
}

// Seconds from `since_ns` to the sensor's first frame recorded after it
// (-1: none).
double FirstFrameAfter(const Recorded& r, uint32_t sensor, int64_t since_ns) {
  auto it = r.body_frames.find(sensor);
  if (it == r.body_frames.end()) return -1;
  for (int64_t t : it->second)
    if (t >= since_ns) return NanosToSeconds(t - since_ns);
  return -1;
}

size_t FramesOf(const Recorded& r, uint32_t sensor) {
  auto it = r.body_frames.find(sensor);
  return it == r.body_frames.end() ? 0 : it->second.size();
}

// A plain TCP connection to the server, for the hostile peers.
int Connect(uint16_t port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

void SendAll(int fd, const std::string& bytes) {
  size_t at = 0;
  while (at < bytes.size()) {
    const ssize_t n =
        ::send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return;
    at += static_cast<size_t>(n);
  }
}

std::string HandshakeBytes(const std::string& token, uint32_t sensor) {
  wire::Envelope m;
  m.mutable_handshake()->set_protocol_version(kProtocolVersion);
  m.mutable_handshake()->set_token(token);
  m.mutable_handshake()->set_sensor_id(sensor);
  m.mutable_handshake()->set_client_name("faults-eval");
  std::string bytes;
  (void)EncodeFrame(m, &bytes);
  return bytes;
}

// Whether the server closed the connection within `seconds`.
bool ClosedWithin(int fd, double seconds) {
  timeval tv{
      static_cast<time_t>(seconds),
      static_cast<suseconds_t>((seconds - static_cast<int>(seconds)) * 1e6)};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  char buffer[4096];
  const int64_t until = SteadyNowNanos() + SecondsToNanos(seconds);
  while (SteadyNowNanos() < until) {
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n == 0) return true;
    if (n < 0) return errno != EAGAIN && errno != EWOULDBLOCK;
  }
  return false;
}

// One row of the table.
struct Row {
  Row(std::string f, std::string i, std::string e)
      : fault(std::move(f)), injected(std::move(i)), expected(std::move(e)) {}
  std::string fault, injected, expected;
  double sent = -1, recorded = -1, lost = -1, fused = -1, peak_rss_mib = -1,
         recovery_s = -1;
  bool pass = false;
  std::string observed;
};

nlohmann::json ToJson(const Row& r) {
  nlohmann::json j = {{"fault", r.fault},
                      {"injected", r.injected},
                      {"expected", r.expected},
                      {"pass", r.pass ? "yes" : "NO"},
                      {"observed", r.observed}};
  auto put = [&](const char* key, double v) {
    j[key] = v >= 0 ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  put("sent", r.sent);
  put("recorded", r.recorded);
  put("lost", r.lost);
  put("fused", r.fused);
  put("peak_rss_mib", r.peak_rss_mib);
  put("recovery_s", r.recovery_s);
  return j;
}

// What `sensor`'s client sent (row->sent, set before) against what the
// server recorded, and the fused frames.
void CountLoss(const Recorded& rec, uint32_t sensor, Row* row) {
  row->recorded = static_cast<double>(FramesOf(rec, sensor));
  row->lost = row->sent - row->recorded;
  row->fused = static_cast<double>(rec.fused);
}

// The frames a client sent, once it has ended (within `wait_s`).
StatusOr<double> FramesSent(Child& client, double wait_s) {
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json summary, ClientSummary(client, wait_s));
  return summary["frames_sent"].get<double>();
}

StatusOr<Row> ClientKills(const std::string& dir, int kills) {
  Row row{"client killed and restarted",
          fmt::format("SIGKILL of sensor 2's client {} times, 1 s apart, "
                      "each restarted at once",
                      kills),
          "healthy client loses nothing; back within 2 s"};
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, "kills", 0));
  TRIMO_ASSIGN_OR_RETURN(
      Child healthy,
      StartClient(dir, "kills-healthy", server.port, 0, kills * 1.0 + 3));
  std::vector<int64_t> restarts;
  for (int k = 0; k < kills; ++k) {
    restarts.push_back(SteadyNowNanos());
    TRIMO_ASSIGN_OR_RETURN(
        Child victim, StartClient(dir, "kills-victim", server.port, 1, 60));
    Sleep(1.0);
    kill(victim.pid, SIGKILL);
    Wait(victim, 5);
  }
  TRIMO_ASSIGN_OR_RETURN(row.sent, FramesSent(healthy, kills + 10.0));
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_RETURN_IF_ERROR(StopServer(server).status());
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  CountLoss(rec, 1, &row);
  double worst = 0;
  int missing = 0;
  for (int64_t t : restarts) {
    const double back = FirstFrameAfter(rec, 2, t);
    if (back < 0) ++missing;
    worst = std::max(worst, back);
  }
  row.recovery_s = worst;
  row.pass = row.lost == 0 && missing == 0 && worst <= 2;
  row.observed =
      fmt::format("{} of {} restarts streamed", kills - missing, kills);
  return row;
}

StatusOr<Row> ServerKill(const std::string& dir) {
  Row row{"server killed while recording",
          "SIGKILL of the server after 3 s, a new one at once on its port",
          "the first recording reads to within 0.1 s of the kill; clients "
          "back within 2 s"};
  TRIMO_ASSIGN_OR_RETURN(Server first, StartServer(dir, "killed", 0));
  TRIMO_ASSIGN_OR_RETURN(Child a,
                         StartClient(dir, "killed-a", first.port, 0, 8));
  TRIMO_ASSIGN_OR_RETURN(Child b,
                         StartClient(dir, "killed-b", first.port, 1, 8));
  Sleep(3);
  const int64_t killed_ns = SteadyNowNanos();
  kill(first.child.pid, SIGKILL);
  Wait(first.child, 5);
  TRIMO_ASSIGN_OR_RETURN(Server second,
                         StartServer(dir, "restarted", first.port));
  const int64_t restarted_ns = SteadyNowNanos();
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json sa, ClientSummary(a, 30));
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json sb, ClientSummary(b, 30));
  row.peak_rss_mib = PeakRssMib(second.child.pid);
  TRIMO_RETURN_IF_ERROR(StopServer(second).status());
  TRIMO_ASSIGN_OR_RETURN(Recorded before, ReadRecorded(first.record));
  TRIMO_ASSIGN_OR_RETURN(Recorded after, ReadRecorded(second.record));
  const double gap_s = NanosToSeconds(killed_ns - before.last_entry_ns);
  const double back = std::max(FirstFrameAfter(after, 1, restarted_ns),
                               FirstFrameAfter(after, 2, restarted_ns));
  row.sent = sa["frames_sent"].get<double>() + sb["frames_sent"].get<double>();
  row.recorded = static_cast<double>(FramesOf(before, 1) + FramesOf(before, 2) +
                                     FramesOf(after, 1) + FramesOf(after, 2));
  row.lost = row.sent - row.recorded;
  row.fused = static_cast<double>(before.fused + after.fused);
  row.recovery_s = back;
  row.pass = gap_s <= 0.1 && back >= 0 && back <= 2;
  row.observed = fmt::format("recording ends {:.3f} s before the kill{}", gap_s,
                             before.tail_problem.empty() ? "" : ", tail cut");
  return row;
}

StatusOr<Row> NetworkStall(const std::string& dir, double stall_s) {
  Row row{fmt::format("network stall {:.1f} s", stall_s),
          fmt::format("a proxy holds every byte of sensor 2's connection for "
                      "{:.1f} s, then delivers",
                      stall_s),
          "no frame lost, no reconnection"};
  const std::string name = fmt::format("stall-{:.1f}", stall_s);
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, name, 0));
  boost::asio::io_context io;
  DelayProxy proxy(io, server.port, 0, 1);
  std::thread io_thread([&io]() { io.run(); });
  TRIMO_ASSIGN_OR_RETURN(
      Child client, StartClient(dir, name + "-client", proxy.port(), 1, 8));
  Sleep(2);
  proxy.Stall(SteadyNowNanos(), stall_s);
  auto summary = ClientSummary(client, 40);
  Sleep(0.5);
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  auto report = StopServer(server);
  boost::asio::post(io, [&]() {
    proxy.Stop();
    io.stop();
  });
  io_thread.join();
  TRIMO_RETURN_IF_ERROR(summary.status());
  TRIMO_RETURN_IF_ERROR(report.status());
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  row.sent = (*summary)["frames_sent"].get<double>();
  CountLoss(rec, 2, &row);
  const int connections = (*summary)["connections"].get<int>();
  row.pass = row.lost == 0 && connections == 1;
  row.observed = fmt::format("{} connection(s)", connections);
  return row;
}

StatusOr<Row> IdlePeers(const std::string& dir) {
  Row row{"idle and slow peers",
          "100 idle connections and 20 sending a byte every 0.5 s (slowloris)",
          "all closed within the 5 s handshake timeout; healthy client loses "
          "nothing"};
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, "idle", 0));
  TRIMO_ASSIGN_OR_RETURN(Child healthy,
                         StartClient(dir, "idle-healthy", server.port, 0, 9));
  std::vector<int> idle, slow;
  for (int i = 0; i < 100; ++i) idle.push_back(Connect(server.port));
  for (int i = 0; i < 20; ++i) slow.push_back(Connect(server.port));
  const std::string hello = HandshakeBytes(kToken, 9);
  const int64_t start = SteadyNowNanos();
  for (size_t b = 0; b < 12; ++b) {
    for (int fd : slow)
      if (fd >= 0 && b < hello.size()) SendAll(fd, hello.substr(b, 1));
    Sleep(0.5);
  }
  int closed = 0;
  for (int fd : idle) closed += fd >= 0 && ClosedWithin(fd, 0.2) ? 1 : 0;
  for (int fd : slow) closed += fd >= 0 && ClosedWithin(fd, 0.2) ? 1 : 0;
  const double took = NanosToSeconds(SteadyNowNanos() - start);
  for (int fd : idle) ::close(fd);
  for (int fd : slow) ::close(fd);
  TRIMO_ASSIGN_OR_RETURN(row.sent, FramesSent(healthy, 30));
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_RETURN_IF_ERROR(StopServer(server).status());
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  CountLoss(rec, 1, &row);
  row.pass = closed == 120 && row.lost == 0 && row.peak_rss_mib < 256;
  row.observed = fmt::format("{} of 120 closed after {:.1f} s", closed, took);
  return row;
}

StatusOr<Row> UnauthenticatedFlood(const std::string& dir) {
  Row row{"unauthenticated flood",
          "200 peers each sending 3 MiB of a 4 MiB frame before any "
          "handshake, then 20 wrong tokens at once",
          "server under 256 MiB; wrong tokens answered after 1 s; healthy "
          "client loses nothing"};
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, "flood", 0));
  TRIMO_ASSIGN_OR_RETURN(Child healthy,
                         StartClient(dir, "flood-healthy", server.port, 0, 8));
  Sleep(0.5);
  std::vector<std::thread> peers;
  const std::string mib(1u << 20, '\0');
  peers.reserve(8);
  for (int t = 0; t < 8; ++t) {
    peers.emplace_back([&]() {
      for (int i = 0; i < 25; ++i) {
        const int fd = Connect(server.port);
        if (fd < 0) continue;
        const uint32_t length = (4u << 20) - 16;
        SendAll(fd, std::string(reinterpret_cast<const char*>(&length), 4));
        for (int k = 0; k < 3; ++k) SendAll(fd, mib);
        ::close(fd);
      }
    });
  }
  for (auto& p : peers) p.join();
  std::atomic<int> answered_late{0};
  std::vector<std::thread> guesses;
  guesses.reserve(20);
  for (int i = 0; i < 20; ++i) {
    guesses.emplace_back([&]() {
      const int fd = Connect(server.port);
      if (fd < 0) return;
      const int64_t start = SteadyNowNanos();
      SendAll(fd, HandshakeBytes("guess", 7));
      if (ClosedWithin(fd, 5) &&
          NanosToSeconds(SteadyNowNanos() - start) >= 0.9)
        ++answered_late;
      ::close(fd);
    });
  }
  for (auto& g : guesses) g.join();
  TRIMO_ASSIGN_OR_RETURN(row.sent, FramesSent(healthy, 30));
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_RETURN_IF_ERROR(StopServer(server).status());
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  CountLoss(rec, 1, &row);
  row.pass = row.peak_rss_mib < 256 && answered_late == 20 && row.lost == 0;
  row.observed = fmt::format("{} of 20 wrong tokens answered after 1 s",
                             answered_late.load());
  return row;
}

StatusOr<Row> OutOfDescriptors(const std::string& dir) {
  Row row{"out of file descriptors",
          "server limited to 40 descriptors, 60 connections held 1.5 s",
          "accepting goes on; a client streams within 2 s of the flood"};
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, "fds", 0, 40));
  std::vector<int> flood;
  flood.reserve(60);
  for (int i = 0; i < 60; ++i) flood.push_back(Connect(server.port));
  Sleep(1.5);
  for (int fd : flood)
    if (fd >= 0) ::close(fd);
  const int64_t after_ns = SteadyNowNanos();
  TRIMO_ASSIGN_OR_RETURN(Child client,
                         StartClient(dir, "fds-client", server.port, 0, 3));
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json summary, ClientSummary(client, 30));
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json report, StopServer(server));
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  row.sent = summary["frames_sent"].get<double>();
  CountLoss(rec, 1, &row);
  row.recovery_s = FirstFrameAfter(rec, 1, after_ns);
  const uint64_t errors = report["peers"]["accept_errors"].get<uint64_t>();
  row.pass =
      errors > 0 && row.lost == 0 && row.recovery_s >= 0 && row.recovery_s <= 2;
  row.observed = fmt::format("{} accept errors, logged", errors);
  return row;
}

StatusOr<Row> HalfOpen(const std::string& dir) {
  Row row{"half-open connection",
          "sensor 2 handshakes and goes silent without closing; its real "
          "client connects 0.3 s later",
          "the client replaces the stale connection within 2 s; every frame "
          "it sent recorded"};
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, "halfopen", 0));
  const int stale = Connect(server.port);
  SendAll(stale, HandshakeBytes(kToken, 2));
  Sleep(0.3);
  const int64_t start_ns = SteadyNowNanos();
  TRIMO_ASSIGN_OR_RETURN(
      Child client, StartClient(dir, "halfopen-client", server.port, 1, 4));
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json summary, ClientSummary(client, 30));
  ::close(stale);
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_RETURN_IF_ERROR(StopServer(server).status());
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  row.sent = summary["frames_sent"].get<double>();
  CountLoss(rec, 2, &row);
  row.recovery_s = FirstFrameAfter(rec, 2, start_ns);
  row.pass = row.lost == 0 && row.recovery_s >= 0 && row.recovery_s <= 2;
  row.observed =
      fmt::format("{} connection attempts", summary["connections"].get<int>());
  return row;
}

// A body frame of `sensor` with one body, joints `z` m in front.
std::string BodyFrameBytes(uint32_t sensor, uint64_t sequence, int64_t t_ns,
                           double z = 2.5) {
  wire::Envelope m;
  wire::BodyFrame* f = m.mutable_body_frame();
  f->set_sensor_id(sensor);
  f->set_sequence(sequence);
  f->set_t_client_ns(t_ns);
  wire::Body* b = f->add_bodies();
  b->set_tracking_id(1);
  for (int j = 0; j < 25; ++j) {
    wire::Joint* joint = b->add_joints();
    joint->mutable_position()->set_x(0.02 * j);
    joint->mutable_position()->set_y(0.8 - 0.05 * j);
    joint->mutable_position()->set_z(z);
    joint->set_state(wire::TRACKED);
  }
  std::string bytes;
  (void)EncodeFrame(m, &bytes);
  return bytes;
}

StatusOr<Row> MisbehavingSensor(const std::string& dir) {
  Row row("sensor with the token misbehaving",
          "sensor 5 sends a frame stamped 1000 s ahead, one stamped before "
          "its previous, 300 frames a second for 3 s against "
          "--max-frame-rate 60, then a joint 1e308 m away",
          "each refused and counted for it alone; the healthy client loses "
          "nothing and stays fused");
  TRIMO_ASSIGN_OR_RETURN(
      Server server,
      StartServer(dir, "misbehaving", 0, 0, {"--max-frame-rate", "60"}));
  TRIMO_ASSIGN_OR_RETURN(Child healthy, StartClient(dir, "misbehaving-healthy",
                                                    server.port, 0, 8));
  Sleep(1);
  const int fd = Connect(server.port);
  std::mutex sending;
  const auto send = [&](const std::string& bytes) {
    std::lock_guard<std::mutex> lock(sending);
    SendAll(fd, bytes);
  };
  send(HandshakeBytes(kToken, 5));
  // The peer answers the server's clock exchanges (its clock is the steady
  // clock), so that its frames are judged as a synced client's.
  std::atomic<bool> answer_ended{false};
  std::thread answering([&]() {
    struct Ended {
      std::atomic<bool>& flag;
      ~Ended() { flag = true; }
    } ended{answer_ended};
    FrameDecoder decoder;
    wire::Envelope m;
    char buffer[65536];
    while (true) {
      const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
      if (n <= 0) return;
      decoder.Feed(std::span<const uint8_t>(
          reinterpret_cast<const uint8_t*>(buffer), static_cast<size_t>(n)));
      while (true) {
        auto next = decoder.Next(&m);
        if (!next.ok() || !*next) break;
        if (!m.has_time_sync_request()) continue;
        wire::Envelope reply;
        wire::TimeSyncReply* r = reply.mutable_time_sync_reply();
        r->set_sequence(m.time_sync_request().sequence());
        r->set_t1_server_ns(m.time_sync_request().t1_server_ns());
        r->set_t2_client_ns(SteadyNowNanos());
        r->set_t3_client_ns(SteadyNowNanos());
        std::string bytes;
        (void)EncodeFrame(reply, &bytes);
        send(bytes);
      }
      if (decoder.failed()) return;
    }
  });
  Sleep(1.5);  // the clock known to within 2 ms
  const int64_t t0 = SteadyNowNanos();
  uint64_t sequence = 0;
  send(BodyFrameBytes(5, sequence++, t0));
  send(BodyFrameBytes(5, sequence++, t0 + SecondsToNanos(1000)));
  send(BodyFrameBytes(5, sequence++, t0 + SecondsToNanos(0.033)));
  send(BodyFrameBytes(5, sequence++, t0 + SecondsToNanos(0.010)));
  const int64_t flood_start = SteadyNowNanos();
  for (int i = 0; i < 900; ++i) {
    send(BodyFrameBytes(5, sequence++, t0 + SecondsToNanos(0.05 + i / 300.0)));
    const int64_t due = flood_start + SecondsToNanos((i + 1) / 300.0);
    const int64_t wait = due - SteadyNowNanos();
    if (wait > 0) Sleep(NanosToSeconds(wait));
  }
  send(BodyFrameBytes(5, sequence++, SteadyNowNanos(), 1e308));
  // The server closes the connection: the answering thread sees it end
  // (and if it does not within 5 s, the connection is shut here).
  const int64_t asked_ns = SteadyNowNanos();
  while (!answer_ended && SteadyNowNanos() - asked_ns < SecondsToNanos(5))
    Sleep(0.02);
  const bool closed = answer_ended;
  ::shutdown(fd, SHUT_RDWR);
  answering.join();
  ::close(fd);
  TRIMO_ASSIGN_OR_RETURN(row.sent, FramesSent(healthy, 30));
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json report, StopServer(server));
  TRIMO_ASSIGN_OR_RETURN(Recorded rec, ReadRecorded(server.record));
  CountLoss(rec, 1, &row);
  nlohmann::json peer;
  for (const auto& c : report["clients"])
    if (c["sensor_id"] == 5) peer = c;
  if (peer.is_null()) return UnavailableError("sensor 5 is not in the report");
  const auto untimely = peer["untimely_frames"].get<uint64_t>();
  const auto backwards = peer["backwards_frames"].get<uint64_t>();
  const auto limited = peer["rate_limited_frames"].get<uint64_t>();
  const bool far_refused = peer["closed_because"].get<std::string>().find(
                               "m from the sensor") != std::string::npos;
  // Sent 904 body frames: 600 pass as the 10 s burst, 3 s x 60 more.
  row.pass = row.lost == 0 && row.fused >= 150 && closed && far_refused &&
             untimely == 1 && backwards == 1 && limited > 0;
  row.observed = fmt::format(
      "sensor 5: {} untimely, {} backwards, {} over the rate, far joint {}",
      untimely, backwards, limited, far_refused ? "refused" : "ACCEPTED");
  return row;
}

// The status line of an HTTP request's answer ("" if none).
std::string HttpStatus(uint16_t port, const std::string& request) {
  const int fd = Connect(port);
  if (fd < 0) return "";
  SendAll(fd, request);
  std::string reply(256, '\0');
  const ssize_t n = ::recv(fd, reply.data(), reply.size(), 0);
  ::close(fd);
  if (n <= 0) return "";
  reply.resize(static_cast<size_t>(n));
  return reply.substr(0, reply.find("\r\n"));
}

StatusOr<Row> ViewerFromElsewhere(const std::string& dir) {
  Row row("viewer read from elsewhere",
          "a WebSocket opened by a page of another origin, a request for "
          "another host name (DNS rebinding), one without the viewer token",
          "the viewer on loopback only; each refused (403); the page with "
          "its token served");
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, "viewer", 0, 0,
                                                    {"--viewer-port", "0",
                                                     "--viewer-token", "vt"}));
  std::string err;
  for (int i = 0; i < 100 && err.find("viewer on") == std::string::npos; ++i) {
    Sleep(0.05);
    err = ReadAll(server.child.err);
  }
  const auto at = err.find("viewer on http://127.0.0.1:");
  if (at == std::string::npos)
    return UnavailableError("no viewer on loopback: " + err);
  const auto port = static_cast<uint16_t>(std::stoi(err.substr(at + 27)));
  const std::string upgrade =
      "Upgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: "
      "dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n";
  const std::string host = fmt::format("Host: 127.0.0.1:{}\r\n", port);
  const std::string other_origin =
      HttpStatus(port, "GET /ws?token=vt HTTP/1.1\r\n" + host + upgrade +
                           "Origin: http://evil.example\r\n\r\n");
  const std::string rebinding =
      HttpStatus(port, fmt::format("GET /state.json?token=vt HTTP/1.1\r\nHost: "
                                   "evil.example:{}\r\n\r\n",
                                   port));
  const std::string no_token =
      HttpStatus(port, "GET /state.json HTTP/1.1\r\n" + host + "\r\n");
  const std::string page =
      HttpStatus(port, "GET /?token=vt HTTP/1.1\r\n" + host + "\r\n");
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_RETURN_IF_ERROR(StopServer(server).status());
  const auto forbidden = [](const std::string& s) {
    return s.find(" 403 ") != std::string::npos;
  };
  row.pass = forbidden(other_origin) && forbidden(rebinding) &&
             forbidden(no_token) && page.find(" 200 ") != std::string::npos;
  row.observed = fmt::format("origin: {}; host: {}; no token: {}; page: {}",
                             other_origin.substr(9), rebinding.substr(9),
                             no_token.substr(9), page.substr(9));
  return row;
}

StatusOr<Row> HostileFiles(const std::string& dir) {
  Row row("hostile files",
          "a folder for a recording, a recording cut halfway, a BVH with "
          "escape sequences in its names, a 50 MB BVH of 480 000 joints",
          "a clear error naming the file (exit 2, --strict for the cut "
          "one), no escape on the terminal, under 256 MiB");
  const std::string bad = dir + "/files";
  std::filesystem::create_directories(bad + "/a-folder.trec");
  // A recording of 1 s, then cut halfway.
  {
    TRIMO_ASSIGN_OR_RETURN(
        Child sim, Start({"simulate", "--out", bad + "/whole.trec", "--seconds",
                          "1", "--quiet"},
                         bad + "/simulate"));
    if (Wait(sim, 60) != 0)
      return UnavailableError("simulate failed: " + ReadAll(sim.err));
    const std::string whole = ReadAll(bad + "/whole.trec");
    std::ofstream(bad + "/cut.trec", std::ios::binary)
        << whole.substr(0, whole.size() / 2);
  }
  std::ofstream(bad + "/escape.bvh")
      << "HIERARCHY\nROOT \x1b[31mHips\x1b[0m\n{\n OFFSET 0 0 0\n CHANNELS 1 "
         "Xposition\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\x1b]0;x\x07\n";
  {
    std::ofstream wide(bad + "/wide.bvh");
    wide << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition "
            "Yposition Zposition Zrotation Xrotation Yrotation\n";
    for (int j = 0; j < 480'000; ++j)
      wide << "  JOINT j" << j
           << "\n  {\n    OFFSET 0 1 0\n    CHANNELS 3 Zrotation Xrotation "
              "Yrotation\n    End Site\n    {\n      OFFSET 0 1 0\n    }\n  "
              "}\n";
    wide << "}\nMOTION\nFrames: 1\nFrame Time: 0.008333\n0\n";
  }
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{"export", bad + "/a-folder.trec", "--format", "csv", "--out",
        bad + "/x.csv"},
       "is a folder, not a file"},
      {{"export", bad + "/cut.trec", "--format", "csv", "--out", bad + "/y.csv",
        "--strict"},
       "cut.trec"},
      {{"info", bad + "/escape.bvh"}, "escape.bvh"},
      {{"info", bad + "/wide.bvh"}, "more than 10000 joints"},
  };
  int good = 0;
  double peak = 0;
  std::string missing;
  for (size_t k = 0; k < cases.size(); ++k) {
    TRIMO_ASSIGN_OR_RETURN(
        Child c, Start(cases[k].args, bad + "/case" + std::to_string(k)));
    double case_peak = 0;
    const int rc = Wait(c, 60, &case_peak);
    peak = std::max(peak, case_peak);
    const std::string said = ReadAll(c.err) + ReadAll(c.out);
    if (rc == 2 && said.find(cases[k].says) != std::string::npos &&
        said.find('\x1b') == std::string::npos &&
        said.find('\x07') == std::string::npos)
      ++good;
    else
      missing += fmt::format(" [{} exit {}: {}]", cases[k].args[0], rc,
                             said.substr(0, 120));
  }
  row.peak_rss_mib = peak;
  row.pass = good == static_cast<int>(cases.size()) && peak < 256;
  row.observed = fmt::format("{} of {} refused as expected{}", good,
                             cases.size(), missing);
  return row;
}

StatusOr<Row> ClockJump(const std::string& dir, double jump_s) {
  Row row(fmt::format("client clock jumps {:+.0f} h", jump_s / 3600),
          fmt::format("sensor 2's clock set {:+.0f} s at 3 s", jump_s),
          "the server notices and re-synchronizes; frames in between "
          "recorded, not fused; fused again within 2 s; none lost");
  const std::string name = fmt::format("jump{:+.0f}", jump_s);
  TRIMO_ASSIGN_OR_RETURN(Server server, StartServer(dir, name, 0));
  TRIMO_ASSIGN_OR_RETURN(
      Child client,
      Start({"client", "--server", fmt::format("127.0.0.1:{}", server.port),
             "--rig", "thesis4", "--sensor", "1", "--seconds", "8",
             "--clock-jump-at", "3", "--clock-jump",
             fmt::format("{:.0f}", jump_s), "--json"},
            dir + "/" + name + "-client"));
  TRIMO_ASSIGN_OR_RETURN(row.sent, FramesSent(client, 30));
  row.peak_rss_mib = PeakRssMib(server.child.pid);
  TRIMO_ASSIGN_OR_RETURN(nlohmann::json report, StopServer(server));
  TRIMO_ASSIGN_OR_RETURN(RecordingContents rec, ReadRecording(server.record));
  // The jump: the first frame stamped far from the one before it; then
  // the first frame fused again (its capture time in server time set).
  int64_t previous_client = 0, jumped_at = 0, fused_again = 0;
  size_t recorded = 0, fused_frames = 0;
  for (const wire::RecordEntry& e : rec.entries) {
    if (e.has_fused()) ++fused_frames;
    if (!e.has_message() || !e.message().has_body_frame() || e.sensor_id() != 2)
      continue;
    ++recorded;
    const int64_t t_client = e.message().body_frame().t_client_ns();
    if (jumped_at == 0 && previous_client != 0 &&
        std::abs(t_client - previous_client) > SecondsToNanos(60))
      jumped_at = e.t_server_ns();
    else if (jumped_at != 0 && fused_again == 0 && e.t_capture_server_ns() != 0)
      fused_again = e.t_server_ns();
    previous_client = t_client;
  }
  row.recorded = static_cast<double>(recorded);
  row.lost = row.sent - row.recorded;
  row.fused = static_cast<double>(fused_frames);
  if (jumped_at != 0 && fused_again != 0)
    row.recovery_s = NanosToSeconds(fused_again - jumped_at);
  uint64_t untimely = 0;
  for (const auto& c : report["clients"])
    if (c["sensor_id"] == 2) untimely = c["untimely_frames"].get<uint64_t>();
  const bool noticed =
      ReadAll(server.child.err).find("its clock jumped") != std::string::npos;
  row.pass =
      noticed && row.lost == 0 && row.recovery_s >= 0 && row.recovery_s <= 2;
  row.observed = fmt::format("jump {}; {} frames untimely in between",
                             noticed ? "noticed" : "NOT noticed", untimely);
  return row;
}

}  // namespace

StatusOr<EvalTable> EvalFaults(const EvalOptions& options) {
  // `sets`: client kills (default 50; the CI's short form gives fewer).
  const int kills = options.sets > 0 ? options.sets : 50;
  const auto dir = std::filesystem::temp_directory_path() /
                   fmt::format("trimo-eval-faults-{}", getpid());
  std::filesystem::create_directories(dir);
  EvalTable table;
  table.name = "faults";
  table.title =
      "Faults injected into real trimo processes on loopback: a healthy "
      "client's frames sent against recorded, fused frames, the server's "
      "peak memory, the time until a client streams again";
  table.columns = {{"fault", "fault"},
                   {"sent", "sent", 1, 0},
                   {"recorded", "recorded", 1, 0},
                   {"lost", "lost", 1, 0},
                   {"fused", "fused", 1, 0},
                   {"peak_rss_mib", "peak MiB", 1, 0},
                   {"recovery_s", "back (s)", 1, 2},
                   {"pass", "pass"},
                   {"observed", "observed"}};
  using Step = std::function<StatusOr<Row>()>;
  const std::string d = dir.string();
  const std::vector<Step> steps = {
      [&] { return ClientKills(d, kills); },
      [&] { return ServerKill(d); },
      [&] { return NetworkStall(d, 0.5); },
      [&] { return NetworkStall(d, 2); },
      [&] { return NetworkStall(d, 4); },
      [&] { return IdlePeers(d); },
      [&] { return UnauthenticatedFlood(d); },
      [&] { return OutOfDescriptors(d); },
      [&] { return HalfOpen(d); },
      [&] { return MisbehavingSensor(d); },
      [&] { return ViewerFromElsewhere(d); },
      [&] { return HostileFiles(d); },
      [&] { return ClockJump(d, 3600); },
      [&] { return ClockJump(d, -3600); },
  };
  int failed = 0;
  for (size_t i = 0; i < steps.size(); ++i) {
    if (options.progress)
      options.progress(static_cast<double>(i) /
                       static_cast<double>(steps.size()));
    StatusOr<Row> row = steps[i]();
    if (!row.ok()) {
      std::filesystem::remove_all(dir);
      return row.status();
    }
    failed += row->pass ? 0 : 1;
    table.rows.push_back(ToJson(*row));
    table.notes.push_back(fmt::format("{}: {}; expected: {}.", row->fault,
                                      row->injected, row->expected));
  }
  std::filesystem::remove_all(dir);
  table.notes.push_back(failed == 0
                            ? "Every row passes."
                            : fmt::format("{} row(s) do not pass.", failed));
  return table;
}

}  // namespace trimo

// SPDX-License-Identifier: Apache-2.0
#pragma once
// The JSON HTTP API as a pure function from request to response, in the manner of
// Boost.Beast's handle_request: it never touches a socket, so every endpoint is
// tested without one, and the server (http_server.hpp) only moves bytes.

#include <atomic>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "staracc/alerts/rules.hpp"
#include "staracc/api/auth.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/store.hpp"
#include "staracc/telemetry/link_counters.hpp"

namespace staracc::api {

struct Request {
  std::string method;  // GET, POST, ...
  std::string target;  // path and query, as sent
  std::string body;
  std::string authorization;         // the Authorization header, if any
  std::string id;                    // names the request in the log; made up when empty
  std::string origin = {};           // the Origin header of a browser's request, if any (CORS)
  std::string if_none_match = {};    // revalidation of a console file (its ETag)
  std::string accept_encoding = {};  // whether a console file may go gzip-compressed
};

struct Response {
  Response() = default;
  Response(int s, std::string type, std::string text)
      : status(s), content_type(std::move(type)), body(std::move(text)) {}
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  std::vector<std::pair<std::string, std::string>> headers;  // beyond the content type
};

// What a link is, and where it stands; the names are those of GET /links and /metrics.
enum class LinkKind : std::uint8_t { kFile, kTcpServer, kTcpClient, kUdp, kDropDir, kRawArchive };
enum class LinkState : std::uint8_t {
  kIdle,        // known, not yet started (or counters before its first state)
  kListening,   // a TCP server or UDP socket waiting for a station
  kConnecting,  // a TCP client dialling a station
  kConnected,   // a station streaming
  kRetrying,    // a TCP client waiting to dial again
  kWatching,    // the drop directory, between files
  kIngesting,   // the drop directory, in a file
  kDone         // the raw archives' recovery at start, finished
};
// "file", "tcp-server", "tcp-client", "udp", "drop-dir", "raw-archive"
std::string_view link_kind_name(LinkKind kind);
// "idle", "listening", "connecting", "connected", "retrying", "watching", "ingesting", "done"
std::string_view link_state_name(LinkState state);

// A link's state and counters, as the daemon knows them.
struct LinkStatus {
  std::string name;
  LinkKind kind = LinkKind::kFile;
  LinkState state = LinkState::kIdle;
  telemetry::LinkCounters counters;  // what its decoder counted
  std::string last_data_time;        // ISO 8601, empty before any data
  std::uint64_t accept_errors = 0;   // connections it could not accept
  std::string last_error;            // the latest of them, with its time
};

// A link's counters at one time; the rates over time are the differences of
// consecutive ones (GET /api/v1/links/{name}/rates). The daemon keeps one every
// kLinkHistoryStep_s for the last kLinkHistoryPoints, in memory.
struct LinkCountersAt {
  double time = 0;  // unix seconds
  std::uint64_t bytes = 0, cadus = 0, frames = 0;
  std::uint64_t frame_errors = 0;  // CRC errors and uncorrectable Reed-Solomon codeblocks
  std::uint64_t packets = 0, packets_missing = 0;
  std::uint64_t samples = 0;  // attitude, aux, orbit-angle and dual samples decoded
};
constexpr double kLinkHistoryStep_s = 10;
constexpr std::size_t kLinkHistoryPoints = 8640;  // a day

// What stands in the way of the service's work, each a sentence for an operator. An
// unauthenticated client reads them (/healthz): no file path, no secret; the log
// carries the whole error.
struct ServiceHealth {
  // It cannot make progress: the store unwritable or gone, a raw archive that cannot
  // be written. /healthz and /readyz answer 503.
  std::vector<std::string> failing;
  // It works but should not be given more now: a backlog over its bound, a link
  // stopped. /readyz answers 503.
  std::vector<std::string> not_ready;
};

// What the API reads and asks of the running service.
class ServiceView {
 public:
  virtual ~ServiceView() = default;
  // The calling thread's connection to the store: for reads (`primary` false) the
  // store or a read replica of it (serve --read-db), for the API's writes
  // (acknowledge, shelve, reprocess) the store itself. A store that cannot be reached
  // is an error of its kind, which the API answers with 503 (unavailable, busy: try
  // again) or 500.
  virtual Result<store::Store*> connection(bool primary) = 0;
  // The calling thread's connection to another mission of the store than the
  // service's own (a request's mission=): the one the API reads through, or with
  // `primary` the store itself. An error when the store has no such mission, or when
  // the service reads its own only (the default).
  virtual Result<store::Store*> mission_store(const std::string& mission, bool primary);
  // The service's mission dictionary (for another mission, the API reads the one its
  // writer recorded in the store).
  virtual const mission::MissionDictionary& mission() const = 0;
  virtual std::vector<LinkStatus> links() const = 0;
  // A link's counters over time, oldest first, the last being now's; none for a link
  // the service does not know.
  virtual std::vector<LinkCountersAt> link_history(const std::string& name) const {
    (void)name;
    return {};
  }
  // What keeps the service from its work now (GET /healthz, /readyz).
  virtual ServiceHealth health() const { return {}; }
  // Prometheus text lines of the service's own metrics (links, ingest, jobs).
  virtual std::string metrics_text() const = 0;
  // A line for the service's log (an operator acknowledged or shelved an alert).
  virtual void log_event(const std::string& line) { (void)line; }
  // A line for the service's error log: a request that failed inside the service.
  virtual void log_error(const std::string& line) { (void)line; }
  // Whether to write a line per request (the log at debug), and that line.
  virtual bool wants_access_log() const { return false; }
  virtual void log_access(const std::string& line) { (void)line; }
  // The alert rules in use (GET /api/v1/alert-rules; the console's limits): the
  // mission's defaults unless the service says otherwise.
  virtual alerts::AlertConfig alert_rules() const {
    return alerts::default_alert_config(mission());
  }
};

struct ApiOptions {
  Access access;  // no tokens: read-only (auth.hpp)
  std::size_t default_limit = 100;
  std::size_t max_limit = 10000;
  double max_analysis_span_s = 86400 * 7.0;  // POST /analyses refuses longer intervals
  // Web origins whose pages may call the API from a browser (CORS), e.g. a Grafana or
  // Open MCT at "https://grafana.example:3000"; "*" for any. None by default.
  std::vector<std::string> cors_origins;
};

// Requests and latencies, for /metrics; updated by the server.
struct HttpMetrics {
  std::atomic<std::uint64_t> requests{0};
  std::atomic<std::uint64_t> errors_4xx{0}, errors_5xx{0};
  std::atomic<std::uint64_t> accept_errors{0};       // connections the server could not accept
  std::atomic<std::uint64_t> handler_exceptions{0};  // connections ended by an exception
  // Bytes of answers built and not yet read by their clients (ServerOptions'
  // answers_memory_limit bounds it).
  std::atomic<std::size_t> answers_held_bytes{0};
  // Latency histogram buckets (seconds) and their counts, Prometheus style.
  static constexpr double kBuckets[] = {0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.1, 1.0};
  std::atomic<std::uint64_t> bucket_counts[std::size(kBuckets) + 1]{};
  std::atomic<std::uint64_t> latency_sum_us{0};

  void record(int status, double seconds);
  std::string text() const;
};

// Whether the answer is computed by the engine, or is a large read: an analysis, an
// orbit's series, a page of samples. The server runs these on its bounded analysis
// pool, so that they never hold up the I/O threads (/healthz) and a flood of them is
// answered 503 rather than held in memory.
bool is_computed(const Request& request);

// The API's endpoints, one per row of its routing table: the method (GET answers HEAD
// too), the path as the OpenAPI document writes it, and whether it is computed.
struct Endpoint {
  std::string_view method, pattern;
  bool heavy = false;
};
std::vector<Endpoint> endpoints();

// Never throws: a bad request is a 4xx naming what is wrong, a failure inside the
// service a 500 that names the request id under which the log has the details.
Response handle_request(const Request& request, ServiceView& service, const ApiOptions& options,
                        const HttpMetrics* metrics = nullptr);

// A new request id, unique within the process ("r<start>-<n>").
std::string next_request_id();

// The OpenAPI 3 document of this API (schema/api/openapi.json).
const std::string& openapi_document();

}  // namespace staracc::api

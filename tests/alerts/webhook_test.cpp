// SPDX-License-Identifier: Apache-2.0
// Webhook delivery against a receiver on loopback that is down, then slow, then up:
// every notification arrives, in order, and once delivered is never sent again.

#include "staracc/alerts/webhook.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "staracc/alerts/alert_json.hpp"
#include "staracc/alerts/engine.hpp"
#include "test_store.hpp"

namespace staracc::alerts {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using namespace std::chrono_literals;

unsigned short free_port() {
  net::io_context io;
  tcp::acceptor a(io, {net::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

// A webhook receiver: records each request's idempotency key and body, answers 200
// after `delay`.
class Receiver {
 public:
  Receiver(unsigned short port, std::chrono::milliseconds delay) : delay_(delay) {
    acceptor_.open(tcp::v4());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind({net::ip::make_address("127.0.0.1"), port});
    acceptor_.listen();
    thread_ = std::thread([this] { serve(); });
  }
  ~Receiver() {
    stop_ = true;
    // A blocking accept does not return when the acceptor is closed from another
    // thread: a connection wakes it.
    beast::error_code ec;
    net::io_context io;
    tcp::socket wake(io);
    wake.connect(acceptor_.local_endpoint(), ec);
    thread_.join();
  }
  std::vector<std::pair<std::string, nlohmann::json>> received() const {
    const std::lock_guard lock(mutex_);
    return received_;
  }

 private:
  void serve() {
    std::vector<std::thread> connections;  // one each, as a real receiver would
    while (!stop_) {
      beast::error_code ec;
      auto socket = std::make_shared<tcp::socket>(io_);
      acceptor_.accept(*socket, ec);
      if (ec || stop_) break;
      connections.emplace_back([this, socket] { answer(*socket); });
    }
    for (auto& t : connections) t.join();
  }
  void answer(tcp::socket& socket) {
    beast::error_code ec;
    beast::flat_buffer buffer;
    http::request<http::string_body> req;
    http::read(socket, buffer, req, ec);
    if (ec) return;
    {
      const std::lock_guard lock(mutex_);
      received_.emplace_back(std::string(req["Idempotency-Key"]),
                             nlohmann::json::parse(req.body()));
    }
    std::this_thread::sleep_for(delay_);
    http::response<http::string_body> res{http::status::ok, 11};
    res.body() = "{}";
    res.prepare_payload();
    http::write(socket, res, ec);
  }
  net::io_context io_;
  tcp::acceptor acceptor_{io_};
  std::chrono::milliseconds delay_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  mutable std::mutex mutex_;
  std::vector<std::pair<std::string, nlohmann::json>> received_;
};

class Webhooks : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("staracc-webhook-" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    store_.emplace(store::Store::open(testing::store_location(dir_, "t.db")).value());
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir_;
  std::optional<store::Store> store_;
};

TEST_F(Webhooks, AReceiverDownThenSlowThenUpGetsEveryNotificationOncePerKey) {
  const unsigned short port = free_port();
  const mission::MissionDictionary mission = mission::default_mission().value();
  AlertConfig config = default_alert_config(mission);
  config.webhooks = {"http://127.0.0.1:" + std::to_string(port) + "/hooks/staracc"};
  config.delivery = {0.2, 5, 300, 7 * 86400.0, ""};
  const AlertEngine engine(config, mission);
  double now = 2e9;
  // Three links out of limits and one back: four notifications.
  telemetry::LinkCounters bad, good;
  bad.cadus = good.cadus = 1000;
  bad.crc_errors = 30;
  for (const char* l : {"a", "b", "c"})
    ASSERT_TRUE(engine.on_link_ingest(store_->alerts(), l, bad, now).ok());
  ASSERT_TRUE(engine.on_link_ingest(store_->alerts(), "a", good, now).ok());
  std::vector<std::string> keys;  // in outbox order
  for (std::int64_t id = 1; id <= 3; ++id) {
    for (const auto& d : store_->outbox().of_alert(id).value()) keys.push_back(d.idempotency_key);
  }
  ASSERT_EQ(keys.size(), 4u);
  std::sort(keys.begin(), keys.end(), [&](const std::string& a, const std::string& b) {
    // The outbox order is the order of the events: alert 1's open, 2's, 3's, then 1's clear.
    auto event = [](const std::string& k) { return std::stoi(k.substr(k.rfind('-') + 1)); };
    return event(a) < event(b);
  });

  // Down for an hour: every attempt fails, the backoff grows to its maximum, nothing
  // is lost.
  int attempts = 0;
  for (double end = now + 3600; now < end; now += 10) {
    for (const auto& o : deliver_due(*store_, config.delivery, now).value()) {
      EXPECT_FALSE(o.result.ok());
      ++attempts;
    }
  }
  // One URL, one notification at a time: 5 s, 10, 20, ... 300 s apart.
  EXPECT_GE(attempts, 12);
  EXPECT_LE(attempts, 20);
  EXPECT_EQ(store_->outbox().counts().value()[store::DeliveryState::kPending], 4);
  EXPECT_EQ(retry_delay_s(config.delivery, 1), 5);
  EXPECT_EQ(retry_delay_s(config.delivery, 3), 20);
  EXPECT_EQ(retry_delay_s(config.delivery, 30), 300);

  std::vector<std::pair<std::string, nlohmann::json>> got;
  {
    // Slow: it answers after the 0.2 s timeout, so each attempt fails though the
    // receiver has the notification; the retry repeats the key.
    Receiver slow(port, 500ms);
    for (int i = 0; i < 3; ++i) {
      now += 301;
      for (const auto& o : deliver_due(*store_, config.delivery, now).value())
        EXPECT_FALSE(o.result.ok());
    }
    std::this_thread::sleep_for(100ms);
    got = slow.received();
  }
  EXPECT_EQ(got.size(), 3u);
  EXPECT_EQ(store_->outbox().counts().value()[store::DeliveryState::kPending], 4);
  {
    Receiver up(port, 0ms);
    for (int i = 0; i < 20 && store_->outbox().counts().value()[store::DeliveryState::kPending] > 0;
         ++i, now += 301) {
      ASSERT_TRUE(deliver_due(*store_, config.delivery, now).ok());
    }
    EXPECT_EQ(store_->outbox().counts().value()[store::DeliveryState::kDelivered], 4);
    for (int i = 0; i < 5; ++i, now += 301)
      EXPECT_TRUE(deliver_due(*store_, config.delivery, now).value().empty());
    const auto more = up.received();
    got.insert(got.end(), more.begin(), more.end());
  }
  // Every key arrived; dropping repeats by key leaves each notification once, in the
  // order of the events.
  std::vector<std::string> first_seen;
  for (const auto& [key, body] : got) {
    EXPECT_EQ(body["idempotency_key"], key);
    if (std::find(first_seen.begin(), first_seen.end(), key) == first_seen.end())
      first_seen.push_back(key);
  }
  EXPECT_EQ(first_seen, keys);
  EXPECT_EQ(got.back().second["event"], "clear");
  EXPECT_EQ(got.back().second["alert"]["rule"], "link_crc_rate");
  EXPECT_EQ(got.back().second["alert"]["subject"], "a");
  // A link's alert has no orbit: the console's page of the alert, and no on-board time.
  EXPECT_EQ(got.back().second["console"], (nlohmann::json{{"alert", "/alerts/1"}}));
  EXPECT_TRUE(got.back().second["orbit_time"].is_null());
  const auto d = store_->outbox().of_alert(1).value();
  EXPECT_EQ(store::delivery_state_name(d[0].state), "delivered");
  EXPECT_GT(d[0].attempts, 1);
}

TEST(Notification, CarriesItsOrbitsOnBoardTimeAndTheConsolesPages) {
  store::AlertRecord a;
  a.id = 12;
  a.rule = "nea";
  a.subject = "CCD z";
  store::AlertEvent e;
  e.orbit = 17;  // the orbit's id; its number is 3641
  e.orbit_number = 3641;
  store::OrbitRecord orbit;
  orbit.id = 17;
  orbit.number = 3641;
  orbit.start = 1767225600;  // 2026-01-01T00:00:00Z, on board
  orbit.end = 1767225600 + 5700.0;
  const nlohmann::json n =
      notification_json(a, e, "staracc-alert-12-event-40", orbit, "https://ops.example:8443");
  EXPECT_EQ(n["orbit_time"]["start"], "2026-01-01T00:00:00.000Z");
  EXPECT_EQ(n["orbit_time"]["end"], "2026-01-01T01:35:00.000Z");
  EXPECT_EQ(n["console"]["alert"], "https://ops.example:8443/alerts/12");
  EXPECT_EQ(n["console"]["orbit"], "https://ops.example:8443/orbits/@17");
  EXPECT_EQ(n["alert"]["orbit"], 3641);
  EXPECT_EQ(n["alert"]["orbit_id"], 17);
}

TEST_F(Webhooks, ANotificationUndeliveredPastTheLimitExpiresVisibly) {
  const mission::MissionDictionary mission = mission::default_mission().value();
  AlertConfig config = default_alert_config(mission);
  config.webhooks = {"http://127.0.0.1:" + std::to_string(free_port()) + "/"};
  config.delivery = {0.2, 1, 60, 600, ""};
  const AlertEngine engine(config, mission);
  telemetry::LinkCounters bad;
  bad.cadus = 100;
  bad.crc_errors = 50;
  ASSERT_TRUE(engine.on_link_ingest(store_->alerts(), "a", bad, 2e9).ok());
  EXPECT_EQ(deliver_due(*store_, config.delivery, 2e9).value().size(), 1u);
  EXPECT_TRUE(deliver_due(*store_, config.delivery, 2e9 + 601).value().empty());
  const auto d = store_->outbox().of_alert(1).value();
  EXPECT_EQ(store::delivery_state_name(d[0].state), "expired");
  EXPECT_NE(d[0].last_error, "");
}

TEST_F(Webhooks, OneUrlsNotificationsDoNotWaitForAnothers) {
  const mission::MissionDictionary mission = mission::default_mission().value();
  AlertConfig config = default_alert_config(mission);
  const unsigned short up_port = free_port();
  const std::string down = "http://127.0.0.1:" + std::to_string(free_port()) + "/down";
  const std::string up = "http://127.0.0.1:" + std::to_string(up_port) + "/up";
  config.webhooks = {down, up};
  config.delivery = {0.2, 60, 300, 7 * 86400.0, ""};
  const AlertEngine engine(config, mission);
  telemetry::LinkCounters bad;
  bad.cadus = 100;
  bad.crc_errors = 50;
  for (const char* l : {"a", "b", "c"})
    ASSERT_TRUE(engine.on_link_ingest(store_->alerts(), l, bad, 2e9).ok());
  Receiver receiver(up_port, 0ms);
  // The daemon runs one delivery loop per URL: the one that is up delivers all three
  // while the other's first notification waits for its retry.
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(deliver_due(*store_, config.delivery, 2e9, up).value().size(), 1u);
  EXPECT_EQ(deliver_due(*store_, config.delivery, 2e9, down).value().size(), 1u);
  EXPECT_TRUE(deliver_due(*store_, config.delivery, 2e9, down)
                  .value()
                  .empty());  // not due before its backoff
  EXPECT_EQ(receiver.received().size(), 3u);
  EXPECT_EQ(store_->outbox().counts().value()[store::DeliveryState::kDelivered], 3);
  EXPECT_EQ(store_->outbox().counts().value()[store::DeliveryState::kPending], 3);
}

TEST(PostJson, RefusesWhatIsNotAPlainHttpUrl) {
  const auto https = post_json("https://example.org/", "{}", "k", 1);
  ASSERT_FALSE(https.ok());
  EXPECT_NE(https.error().find("only http://"), std::string::npos) << https.error();
  const auto no_host = post_json("http:///x", "{}", "k", 1);
  ASSERT_FALSE(no_host.ok());
  EXPECT_NE(no_host.error().find("no host"), std::string::npos) << no_host.error();
}

}  // namespace
}  // namespace staracc::alerts

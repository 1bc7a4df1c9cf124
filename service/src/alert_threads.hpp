#pragma once
// The daemon's alert loops (docs/alerts.md): one watches the links — their ingests
// against the CRC and lost-frame rules, their silence while connected — and one per
// webhook URL delivers the outbox, so a slow receiver holds up only its own
// notifications. Each runs on its own thread with its own store connection until
// `stop`.

#include <atomic>
#include <string>

#include "links.hpp"
#include "staracc/alerts/engine.hpp"
#include "staracc/alerts/webhook.hpp"

namespace staracc::service {

// A log line per alert transition: opening and escalating as warnings, clearing as
// information, updates at debug level.
void log_transition(const store::AlertTransition& t);

void watch_links(const std::string& db, const alerts::AlertEngine& engine,
                 const LinkRegistry& registry, const std::atomic<bool>& stop, double period_s = 10);

void deliver_webhooks(const std::string& db, const alerts::DeliveryOptions& options,
                      const std::string& url, const std::atomic<bool>& stop, double period_s = 0.5);

}  // namespace staracc::service

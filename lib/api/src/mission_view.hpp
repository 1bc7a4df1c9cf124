// SPDX-License-Identifier: Apache-2.0
#pragma once
// The service as one request sees it when it names another mission of the store than
// the service's own (mission=, docs/operations.md "The API"): that mission's store
// connections and dictionary, the service's own logs and metrics, and no links (a
// daemon's links carry its own mission). Internal to the API.

#include <memory>
#include <string>

#include "staracc/api/handler.hpp"
#include "staracc/core/result.hpp"

namespace staracc::api {

class MissionView final : public ServiceView {
 public:
  // The view of `mission` through `service`. Errors by kind: kNotFound when the store
  // holds no dictionary of it (its writer records one, store::Store::open); kCorrupt
  // for one that does not parse; the store's own kind when it cannot be read.
  static Result<std::unique_ptr<MissionView>> open(ServiceView& service,
                                                   const std::string& mission);

  Result<store::Store*> connection(bool primary) override;
  const mission::MissionDictionary& mission() const override { return *dictionary_; }
  std::vector<LinkStatus> links() const override { return {}; }
  std::string metrics_text() const override { return service_.metrics_text(); }
  void log_event(const std::string& line) override { service_.log_event(line); }
  void log_error(const std::string& line) override { service_.log_error(line); }
  bool wants_access_log() const override { return service_.wants_access_log(); }
  void log_access(const std::string& line) override { service_.log_access(line); }

 private:
  MissionView(ServiceView& service, std::string mission, store::Store& read,
              std::shared_ptr<const mission::MissionDictionary> dictionary)
      : service_(service),
        mission_(std::move(mission)),
        read_(&read),
        dictionary_(std::move(dictionary)) {}

  ServiceView& service_;
  std::string mission_;
  store::Store* read_;
  std::shared_ptr<const mission::MissionDictionary> dictionary_;
};

}  // namespace staracc::api

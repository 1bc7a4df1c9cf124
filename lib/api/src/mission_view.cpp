// SPDX-License-Identifier: Apache-2.0
#include "mission_view.hpp"

#include <map>
#include <mutex>

#include "query.hpp"

namespace staracc::api {
namespace {

// The dictionaries read from the store, parsed once each: a request of another
// mission reads its JSON (one row) and finds it parsed here. Few texts ever arrive (a
// mission's dictionary changes with a new release of its writer), so none is dropped.
Result<std::shared_ptr<const mission::MissionDictionary>> parsed(const std::string& name,
                                                                 const std::string& json) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const mission::MissionDictionary>> by_text;
  const std::lock_guard lock(mutex);
  if (auto it = by_text.find(json); it != by_text.end()) return it->second;
  auto d = mission::parse_mission(json, "the dictionary of mission " + name + " in the store");
  if (!d) return d.failure();
  auto shared = std::make_shared<const mission::MissionDictionary>(std::move(d).value());
  by_text.emplace(json, shared);
  return shared;
}

}  // namespace

Result<std::unique_ptr<MissionView>> MissionView::open(ServiceView& service,
                                                       const std::string& mission) {
  // The mission is in the store (the router asked): a failure to open it is the store's.
  auto read = service.mission_store(mission, false);
  if (!read) return read.failure().in("mission " + mission + ": ");
  auto json = read.value()->mission_dictionary(read.value()->mission());
  if (!json) return json.failure().in("the dictionary of mission " + mission + ": ");
  if (json.value().empty()) {
    return make_error(
        ErrorKind::kNotFound,
        "mission " + mission + " has no dictionary in the store: its ingest or daemon records it");
  }
  // A dictionary its writer stored and this release cannot read is the store's fault,
  // not the request's.
  auto dictionary = parsed(mission, json.value());
  if (!dictionary) return make_error(ErrorKind::kCorrupt, dictionary.error());
  return std::unique_ptr<MissionView>(
      new MissionView(service, mission, *read.value(), std::move(dictionary).value()));
}

Result<store::Store*> MissionView::connection(bool primary) {
  if (!primary) return read_;
  auto store = service_.mission_store(mission_, true);
  if (!store) return store.failure().in("mission " + mission_ + ": ");
  return store;
}

}  // namespace staracc::api

// SPDX-License-Identifier: Apache-2.0
#pragma once
// Prometheus's text exposition format, version 0.0.4: each family's HELP and TYPE once,
// then its samples, label values escaped. Checked by `promtool check metrics` in the
// tests. Every metric StarAcc exports is written through this.

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace staracc::api {

class Exposition {
 public:
  using Labels = std::initializer_list<std::pair<std::string_view, std::string_view>>;

  // Starts a family; `type` is counter, gauge, summary or histogram. A family's samples
  // must follow it, before the next family.
  Exposition& family(std::string_view name, std::string_view type, std::string_view help);
  // A sample of the current family: `name` is the family's, or with a suffix
  // (_sum, _count, _bucket). Integral values are written without a fraction.
  Exposition& sample(std::string_view name, Labels labels, double value);
  Exposition& sample(std::string_view name, double value) { return sample(name, {}, value); }

  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

}  // namespace staracc::api

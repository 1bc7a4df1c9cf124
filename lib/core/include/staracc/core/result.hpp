#pragma once
// Result<T>: a value, or an error message that says what went wrong, where, and what
// to do; Result<void>: success, or that message. The one failure shape of the code:
// for failures a caller can handle (bad files, bad options, bad input, a busy
// database); a broken invariant uses STARACC_ENSURE instead.

#include <string>
#include <utility>
#include <variant>

#include "staracc/core/ensure.hpp"

namespace staracc {

struct Error {
  std::string message;
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}      // NOLINT: implicit by design
  Result(Error error) : state_(std::move(error)) {}  // NOLINT: implicit by design

  bool ok() const { return std::holds_alternative<T>(state_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& {
    STARACC_ENSURE(ok(), "value() of a failed Result");
    return std::get<T>(state_);
  }
  T& value() & {
    STARACC_ENSURE(ok(), "value() of a failed Result");
    return std::get<T>(state_);
  }
  // By value, so that `for (auto& x : f().value())` does not read a dead temporary.
  T value() && {
    STARACC_ENSURE(ok(), "value() of a failed Result");
    return std::get<T>(std::move(state_));
  }
  const std::string& error() const {
    STARACC_ENSURE(!ok(), "error() of a successful Result");
    return std::get<Error>(state_).message;
  }

 private:
  std::variant<T, Error> state_;
};

// Success, or an error: for what returns no value (a write, a check). An absent row
// is not an error: a lookup returns Result<std::optional<T>>.
template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), failed_(true) {}  // NOLINT: implicit by design

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const std::string& error() const {
    STARACC_ENSURE(failed_, "error() of a successful Result");
    return error_.message;
  }

 private:
  Error error_;
  bool failed_ = false;
};

inline Error make_error(std::string message) { return Error{std::move(message)}; }

}  // namespace staracc

// SPDX-License-Identifier: Apache-2.0
#pragma once
// Result<T>: a value, or an error message that says what went wrong, where, and what
// to do; Result<void>: success, or that message. The one failure shape of the code:
// for failures a caller can handle (bad files, bad options, bad input, a busy
// database); a broken invariant uses STARACC_ENSURE instead. An error has a kind, for
// the few decisions a caller makes on it (retry, reconnect, give up, which HTTP
// status); the message is for people.

#include <cstdint>
#include <string>
#include <utility>
#include <variant>

#include "staracc/core/ensure.hpp"

namespace staracc {

// What a caller may do about an error. Most are kFailed: the message is all there is.
enum class ErrorKind : std::uint8_t {
  kFailed,        // anything not below
  kInvalidInput,  // the input is wrong (a file, an option, a request): fix it, do not retry
  kNotFound,      // what was named does not exist
  kBusy,          // another writer holds a lock: the same call may succeed shortly
  kUnavailable,   // the store cannot be reached or written now (connection lost, disk
                  // full, read-only, I/O error): retry with backoff, reconnect
  kCorrupt,       // the store's data is damaged: no retry helps, an operator must act
};

// "failed", "invalid_input", "not_found", "busy", "unavailable", "corrupt"
const char* error_kind_name(ErrorKind kind);

struct Error {
  std::string message;
  ErrorKind kind = ErrorKind::kFailed;
  // The same error with `prefix` before its message (where it happened), kind kept.
  Error in(const std::string& prefix) const { return {prefix + message, kind}; }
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
  const std::string& error() const { return failure().message; }
  ErrorKind kind() const { return failure().kind; }
  // The error whole, message and kind, to forward: `return r.failure();`.
  const Error& failure() const {
    STARACC_ENSURE(!ok(), "failure() of a successful Result");
    return std::get<Error>(state_);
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
  const std::string& error() const { return failure().message; }
  ErrorKind kind() const { return failure().kind; }
  const Error& failure() const {
    STARACC_ENSURE(failed_, "failure() of a successful Result");
    return error_;
  }

 private:
  Error error_;
  bool failed_ = false;
};

inline Error make_error(std::string message) { return Error{std::move(message)}; }
inline Error make_error(ErrorKind kind, std::string message) {
  return Error{std::move(message), kind};
}

// Forwards a failed Result's error, kind and all, from a function returning a Result:
//   STARACC_TRY(tx.begin());
#define STARACC_TRY(expr)                            \
  do {                                               \
    if (auto staracc_try_ = (expr); !staracc_try_) { \
      return staracc_try_.failure();                 \
    }                                                \
  } while (false)

}  // namespace staracc

#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace trimo {

// What kind of failure a Status reports. Callers branch on the code; the
// message is for people.
enum class StatusCode {
  kOk,
  kInvalidArgument,
  kNotFound,
  kAlreadyExists,
  kDataLoss,
  kOutOfRange,
  kFailedPrecondition,
  kPermissionDenied,
  kResourceExhausted,
  kUnavailable,
  kUnimplemented,
  kInternal,  // stays last: kStatusCodeCount counts up to it
};
inline constexpr size_t kStatusCodeCount =
    static_cast<size_t>(StatusCode::kInternal) + 1;

// The outcome of an operation that can fail on bad data or the outside world.
// Everything on the real-time path and every parser returns one instead of
// throwing, so one bad input never stops the rest of the system.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message)
      : code_(code), message_(std::move(message)) {}

  static Status Ok() { return {}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // "INVALID_ARGUMENT: message", or "OK".
  std::string ToString() const;

  // A copy whose message is prefixed by `context` and ": ".
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// `text` safe to print on a terminal: control characters (escape
// sequences from a damaged file among them) written as \xHH; tabs and
// newlines kept.
std::string PrintableText(const std::string& text);

// Name of a code in upper snake case ("DATA_LOSS").
const char* StatusCodeName(StatusCode code);

inline Status InvalidArgumentError(std::string m) {
  return {StatusCode::kInvalidArgument, std::move(m)};
}
inline Status NotFoundError(std::string m) {
  return {StatusCode::kNotFound, std::move(m)};
}
inline Status AlreadyExistsError(std::string m) {
  return {StatusCode::kAlreadyExists, std::move(m)};
}
inline Status DataLossError(std::string m) {
  return {StatusCode::kDataLoss, std::move(m)};
}
inline Status OutOfRangeError(std::string m) {
  return {StatusCode::kOutOfRange, std::move(m)};
}
inline Status FailedPreconditionError(std::string m) {
  return {StatusCode::kFailedPrecondition, std::move(m)};
}
inline Status PermissionDeniedError(std::string m) {
  return {StatusCode::kPermissionDenied, std::move(m)};
}
inline Status ResourceExhaustedError(std::string m) {
  return {StatusCode::kResourceExhausted, std::move(m)};
}
inline Status UnavailableError(std::string m) {
  return {StatusCode::kUnavailable, std::move(m)};
}
inline Status InternalError(std::string m) {
  return {StatusCode::kInternal, std::move(m)};
}

// A value or the Status that explains why there is none.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(T value) : data_(std::move(value)) {}  // NOLINT: implicit by design
  StatusOr(Status status) : data_(std::move(status)) {  // NOLINT
    if (std::get<Status>(data_).ok()) {
      data_ = Status(StatusCode::kInternal, "StatusOr built from an OK status");
    }
  }

  bool ok() const { return std::holds_alternative<T>(data_); }
  const Status& status() const {
    static const Status kOkStatus;
    return ok() ? kOkStatus : std::get<Status>(data_);
  }
  // Requires ok().
  T& value() & { return std::get<T>(data_); }
  const T& value() const& { return std::get<T>(data_); }
  T&& value() && { return std::get<T>(std::move(data_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  std::variant<Status, T> data_;
};

}  // namespace trimo

#define TRIMO_CONCAT_INNER_(a, b) a##b
#define TRIMO_CONCAT_(a, b) TRIMO_CONCAT_INNER_(a, b)

// Returns early from the enclosing function if `expr` yields a non-OK Status.
// The status's name is unique to each use, so that `expr` may hold a lambda
// that uses the macro itself.
#define TRIMO_RETURN_IF_ERROR(expr) \
  TRIMO_RETURN_IF_ERROR_NAMED_(expr, TRIMO_CONCAT_(trimo_status_, __COUNTER__))
#define TRIMO_RETURN_IF_ERROR_NAMED_(expr, name)        \
  do {                                                  \
    ::trimo::Status name = (expr);                      \
    /* name is a variable's name, not an expression: */ \
    /* NOLINTNEXTLINE(bugprone-macro-parentheses) */    \
    if (!name.ok()) {                                   \
      return name;                                      \
    }                                                   \
  } while (false)

// `TRIMO_ASSIGN_OR_RETURN(auto x, F());` binds the value or returns the error.
#define TRIMO_ASSIGN_OR_RETURN(lhs, expr)                 \
  auto TRIMO_CONCAT_(trimo_or_, __LINE__) = (expr);       \
  if (!TRIMO_CONCAT_(trimo_or_, __LINE__).ok()) {         \
    return TRIMO_CONCAT_(trimo_or_, __LINE__).status();   \
  }                                                       \
  /* lhs is a declaration, it cannot be parenthesized: */ \
  /* NOLINTNEXTLINE(bugprone-macro-parentheses) */        \
  lhs = std::move(TRIMO_CONCAT_(trimo_or_, __LINE__)).value()

#pragma once
// Errors in user input (files, scene fields, CLI flags). A loader returns Expected<T>: either the
// value or an Error naming the file, the line (0 when unknown) and the field. Tools print
// Error::ToString() as one line and exit with code 1:
//   scenes/ankle.toml:14: body[1].center_mm: expected 3 numbers, got 2

#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

#include "voxel/base/demand.h"

namespace jointsynth {

struct Error {
  std::string file;     // as given by the user (relative paths stay relative)
  int line = 0;         // 1-based; 0 when the format has no lines (binary files)
  std::string field;    // dotted key path, e.g. "body[1].center_mm"; may be empty
  std::string message;  // what was found and what was expected

  /// "file:line: field: message", leaving out the empty parts.
  std::string ToString() const;
};

/// Thrown only *inside* loaders to unwind deep parsing code; public APIs return Expected<T>.
class InputError : public std::runtime_error {
 public:
  explicit InputError(Error error) : std::runtime_error(error.ToString()), error_(std::move(error)) {}
  const Error& error() const { return error_; }

 private:
  Error error_;
};

/// A value or an Error (std::expected is C++23).
template <class T>
class Expected {
 public:
  Expected(T value) : v_(std::move(value)) {}       // NOLINT: implicit by design
  Expected(Error error) : v_(std::move(error)) {}   // NOLINT: implicit by design
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { JOINTSYNTH_DEMAND(ok()); return std::get<0>(v_); }
  const T& value() const& { JOINTSYNTH_DEMAND(ok()); return std::get<0>(v_); }
  T&& value() && { JOINTSYNTH_DEMAND(ok()); return std::get<0>(std::move(v_)); }
  const Error& error() const { JOINTSYNTH_DEMAND(!ok()); return std::get<1>(v_); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::variant<T, Error> v_;
};

}  // namespace jointsynth

// Result<T>: a value or an error, for errors that cross a library boundary
// (file I/O, image loading, the motion planner). Exceptions are for
// programmer errors.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace ilmr {

enum class DiagId : uint16_t;

// An error: its registry id (grammar/diagnostics.def) and its message, the
// id's template filled (RunError). The id travels with the message to every
// place that shows it; nothing parses it back from text. Libraries with no
// registry rows of their own (file I/O, images) give none: their callers
// wrap the message in one (CliIo, ImageInvalid).
struct Error {
  Error() = default;
  Error(std::string text) : message(std::move(text)) {}  // NOLINT(google-explicit-constructor)
  Error(const char* text) : message(text) {}             // NOLINT(google-explicit-constructor)
  Error(DiagId which, std::string text) : id(which), message(std::move(text)) {}
  std::optional<DiagId> id;
  std::string message;
};

template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Error e) : v_(std::move(e)) {}      // NOLINT(google-explicit-constructor)
  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() { return std::get<0>(v_); }
  const T& value() const { return std::get<0>(v_); }
  T& operator*() { return value(); }
  T* operator->() { return &value(); }
  const std::string& error() const { return std::get<1>(v_).message; }
  // The error with its id.
  const Error& err() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Reads a whole regular file of at most limits::kMaxSourceBytes; the error
// says why not (missing, too large, or a directory, FIFO or device, which
// are refused without reading: a FIFO would block, /dev/zero never ends).
Result<std::string> ReadFile(const std::string& path);
// The same with another size limit (program images: kMaxImageBytes).
Result<std::string> ReadFile(const std::string& path, size_t max_bytes);

}  // namespace ilmr

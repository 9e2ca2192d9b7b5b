#pragma once
/// The one error type dhik throws, and only at its boundaries: building a robot, reading a file.
/// Solvers never throw; they return an IkStatus.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace dhik {

/// Where an error was found and what was wrong. Every field but `message` is optional, so a
/// builder error can name a joint and field, and a file error adds the file and line.
struct ErrorContext {
  std::string file;                  ///< the file, when the error comes from one
  std::optional<std::int64_t> line;  ///< 1-based line in that file (64-bit: target files of any length)
  std::optional<int> joint;          ///< 1-based joint index
  std::string field;                 ///< the field, e.g. "alpha" or "limits"
  std::string value;                 ///< the offending value as written
};

class Error : public std::runtime_error {
 public:
  Error(ErrorContext context, const std::string& message);

  [[nodiscard]] const ErrorContext& context() const noexcept { return context_; }
  /// The message alone, without the location prefix that what() carries.
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

  /// A copy with the file (and line, where this error has none) filled in.
  [[nodiscard]] Error with_location(const std::string& file, std::optional<std::int64_t> line) const;

 private:
  ErrorContext context_;
  std::string message_;
};

}  // namespace dhik

#pragma once
// Argument checks at the public functions' boundaries: a wrong size or a workspace made for another
// robot throws dhik::Error naming the function, the argument, the expected and the given size.

#include <cstddef>
#include <cstdint>

#include "dhik/error.hpp"

namespace dhik::detail {

[[noreturn]] void throw_size_error(const char* function, const char* argument, std::size_t expected, std::size_t given);
[[noreturn]] void throw_workspace_error(const char* function, std::size_t workspace_dof, std::size_t robot_dof);

/// `argument` must have `expected` entries (one per joint).
inline void check_size(const char* function, const char* argument, std::ptrdiff_t given, std::size_t expected) {
  if (given < 0 || static_cast<std::size_t>(given) != expected)
    throw_size_error(function, argument, expected, given < 0 ? 0 : static_cast<std::size_t>(given));
}

/// A workspace remembers the fingerprint and the DoF of the robot it was made for.
inline void check_workspace(const char* function, std::uint64_t ws_fingerprint, std::size_t ws_dof,
                            std::uint64_t robot_fingerprint, std::size_t robot_dof) {
  if (ws_fingerprint != robot_fingerprint || ws_dof != robot_dof) throw_workspace_error(function, ws_dof, robot_dof);
}

}  // namespace dhik::detail

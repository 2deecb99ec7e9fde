// The tool's exit codes, one meaning each (printed by --help, listed in the README).
#pragma once

namespace voxroad::cli {

inline constexpr int kExitOk = 0;             ///< the command did what it was asked
inline constexpr int kExitInternalError = 1;  ///< a bug or a system failure (out of memory, ...)
inline constexpr int kExitBadInput = 2;       ///< a bad file, option value or query point
inline constexpr int kExitNoPath = 3;         ///< plan: no path (goal unreachable, time limit)

/// The --help footer that lists them.
inline constexpr const char* kExitCodesHelp =
    "Exit codes: 0 done; 1 internal error; 2 bad input (file, option, point); 3 plan found no "
    "path.";

}  // namespace voxroad::cli

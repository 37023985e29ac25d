// Exit codes of the avatar-eval CLI. Documented in README.md ("Exit codes");
// every subcommand uses the same table.
#pragma once

#include "decoder/error.h"

namespace ae {

enum ExitCode : int {
  kExitOk = 0,          // success
  kExitRegression = 1,  // `check` found a regression (reserved for it)
  kExitUsage = 2,       // unknown flag, bad option value, missing argument
  kExitBadInput = 3,    // malformed or inconsistent input data
  kExitIo = 4,          // a file that cannot be found, read or written
  kExitInternal = 5,    // a bug or an unexpected library failure
  // `check` and `compare-images` follow diff's convention instead of the
  // table above, because CI scripts branch on it: 0 = same (within
  // tolerance), 1 = different (regressed / failed), 2 = trouble (any error:
  // bad flag, unreadable or malformed input, wrong schema). A CI step can then
  // tell "the model got worse" (1) from "the check itself is broken" (2).
  kExitCheckTrouble = 2,
};

inline int ExitCodeFor(Error::Kind kind) {
  switch (kind) {
    case Error::Kind::kUsage:
      return kExitUsage;
    case Error::Kind::kInput:
      return kExitBadInput;
    case Error::Kind::kIo:
      return kExitIo;
    case Error::Kind::kInternal:
      return kExitInternal;
  }
  return kExitInternal;
}

}  // namespace ae

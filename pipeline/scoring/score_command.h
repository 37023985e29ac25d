// The `score` command line that reproduces a scored sequence, recorded in
// results.json ("sequences[].command") so a baseline says what made it.
#pragma once

#include <string>

#include "pipeline/scoring/score_job.h"

namespace ae {

// "avatar-eval score --avatar amara --gt G --pred P ...": every option of
// `o` that changes the scores and differs from its default, in the CLI's
// spelling, values shell-quoted where needed. Left out on purpose, so that
// the same scores always record the same command: --frames (results.json has
// "frames"), --out, --cache/--no-cache, --threads, --full-frames (the same
// bytes by construction) and --items. Arrays passed in memory (the Python
// module) appear as "<array>". A canonical form, not the literal argv: the
// order is the CLI's help order.
std::string ScoreCommand(const ScoreJobOptions& o);

// Single-quotes `s` for a POSIX shell unless it is made of safe characters.
std::string ShellQuote(const std::string& s);

}  // namespace ae

// The tool's version, written into results and printed by --version.
#pragma once

namespace ae {
constexpr const char* kToolVersion = "0.2.0";

// The git commit the binary was built from (40 hex digits, "-dirty" when
// tracked files differed from it at build time), or "unknown" outside a git
// checkout. Recorded in results.json ("tool.commit") as provenance.
const char* ToolCommit();
}  // namespace ae

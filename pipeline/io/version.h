// The tool's version, written into results and printed by --version.
#pragma once

namespace ae {
constexpr const char* kToolVersion = "0.2.0";
}  // namespace ae

#include "pipeline/io/version.h"

#include "ae_commit.h"  // generated in the build tree (scripts/cmake/write_commit.cmake)

namespace ae {
const char* ToolCommit() { return AE_TOOL_COMMIT; }
}  // namespace ae

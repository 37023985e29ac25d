// Whole-file writes that are all or nothing: the bytes go to a hidden
// temporary beside the target, which is renamed over it only once every byte
// is written, so a reader (or a later run) never sees a partial file.
#pragma once

#include <string>

namespace ae {

// Writes `bytes` to `path` atomically. Throws ae::Error(kIo) naming the path;
// a failed write leaves the old file (if any) and no temporary.
void WriteFileAtomic(const std::string& path, const std::string& bytes);

}  // namespace ae

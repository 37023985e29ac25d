// A check of an OpenEXR file's headers before OpenEXR reads them. OpenEXR
// (3.1, Debian 12) allocates what a header claims before reading it: an
// attribute's declared size (a 1.8 GB "string" in a 1 kB file), and an
// offset table sized by the data window or chunkCount. This walks the
// headers of the bytes in memory, refusing claims the file cannot back and
// windows over the input limits (decoder/input_limits.h), so such a file is
// a one-line ae::Error instead of an out-of-memory kill.
#pragma once

#include <cstddef>
#include <string>

namespace ae {

// Checks every header of the EXR `data` (`size` bytes; single- or
// multi-part). Throws ae::Error(kInput) naming `context`, the part, the
// attribute and the value. Bytes that are not an EXR (no magic) pass: the
// caller's decoder reports them.
void CheckExrHeaders(const std::string& context, const unsigned char* data, size_t size);

}  // namespace ae

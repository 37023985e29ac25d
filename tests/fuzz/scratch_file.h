// Scratch files for the libFuzzer harnesses: most readers take a path, so a
// harness writes each input to a file in a folder of its own process and
// hands the reader that path.
//
// The folder is /dev/shm/ae-fuzz-<pid> (memory, so the millions of writes
// of a run cost no disk), or $TMPDIR (else /tmp) when /dev/shm is not
// writable. It is made on first use and removed with everything in it when
// the process exits normally; a crashed run leaves it behind, named by its
// pid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace ae::fuzz {

// The folder (created on first call).
const std::string& ScratchDir();

// Writes `size` bytes to ScratchDir()/name (replacing it) and returns the
// path. Aborts when the file cannot be written: a harness that cannot write
// its input tests nothing.
std::string WriteScratchFile(const std::string& name, const uint8_t* data, size_t size);
std::string WriteScratchFile(const std::string& name, const std::string& bytes);

// The bytes of a file beside the sources (AE_SOURCE_DIR/relative), for
// fixed companions of an input (a scheme, a glTF buffer). Aborts when it
// cannot be read.
std::string ReadSourceFile(const std::string& relative);

}  // namespace ae::fuzz

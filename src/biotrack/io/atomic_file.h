#pragma once
// Every output file is written to a temporary name beside it and renamed into place, so a
// killed run never leaves a half-written file (docs/config.md).

#include <string>

namespace biotrack {

/// Writes `content` to `path` atomically (temporary file, flush, rename). Creates missing
/// parent folders. Throws InputError naming the path when it cannot.
void WriteFileAtomically(const std::string& path, const std::string& content);

/// The whole content of a file; InputError if missing or unreadable.
std::string ReadFile(const std::string& path);

}  // namespace biotrack

#pragma once
// Whole-file text I/O for the engine's boundaries. Writes are atomic (temporary file in
// the same folder, then rename) so a crash or a bad input never leaves half a file.
#include <cstddef>
#include <string>
#include <string_view>

#include "core/result.h"

namespace fes {

Result<std::string> readTextFile(const std::string& path);
// Returns an empty string on success, otherwise the reason.
std::string writeTextFileAtomically(const std::string& path, const std::string& content);

// The 1-based line of the first byte sequence in `text` that is not UTF-8 (overlong and
// surrogate forms included), or 0 when all of it is: a reader says so instead of quoting
// the raw bytes.
std::size_t firstNonUtf8Line(std::string_view text);

}  // namespace fes

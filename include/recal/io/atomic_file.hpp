#pragma once
// Crash-safe file replacement: write to a temporary file beside the target, flush and fsync it, rename it over the
// target, fsync the directory. Readers see either the old or the new content, never a mix or a truncated file.

#include <filesystem>
#include <string_view>

namespace recal {

/// Throws recal::Error (kind kRuntime) naming `file` when any step fails; the temporary file is removed then.
void write_file_atomically(const std::filesystem::path& file, std::string_view bytes);

}  // namespace recal

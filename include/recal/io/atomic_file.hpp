#pragma once
// Crash-safe file replacement: write to a temporary file beside the target, flush and fsync it, rename it over the
// target, fsync the directory. Readers see either the old or the new content, never a mix or a truncated file.

#include <filesystem>
#include <string_view>

namespace recal {

/// Throws recal::Error (kind kRuntime) naming `file` when any step fails; the temporary file is removed then.
/// With `durable` false the two fsync calls are skipped: the replacement is still atomic for concurrent readers
/// (they never see a partial file) but may be lost on power failure; for bulk data such as recording frames.
/// Thread-safety: concurrent calls for different files are safe; for the same file the last rename wins.
void write_file_atomically(const std::filesystem::path& file, std::string_view bytes, bool durable = true);

}  // namespace recal

#pragma once
// Whole-file reads shared by the io readers (internal to recal_io).

#include <filesystem>
#include <string>

namespace recal::io_detail {

/// The whole file; throws recal::Error naming the file when it is missing, a directory or unreadable.
std::string read_file_bytes(const std::filesystem::path& file);

/// Splits text into lines (without "\n" or "\r\n").
template <typename Callback>
void for_each_line(const std::string& text, Callback&& callback) {
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::size_t stop = end;
    if (stop > start && text[stop - 1] == '\r') --stop;
    callback(text.substr(start, stop - start));
    start = end + 1;
  }
}

}  // namespace recal::io_detail

#include "file_bytes.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "recal/core/error.hpp"

namespace recal::io_detail {

std::string read_file_bytes(const std::filesystem::path& file) {
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) throw Error(file.string(), "file does not exist");
  if (std::filesystem::is_directory(status)) throw Error(file.string(), "is a directory, expected a file");
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw Error(file.string(), std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream bytes;
  bytes << stream.rdbuf();
  if (stream.bad()) throw Error(file.string(), "read failed");
  return bytes.str();
}

}  // namespace recal::io_detail

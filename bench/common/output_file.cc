#include "bench/common/output_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <unistd.h>

#include "core/error.h"

namespace modalbench {

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  namespace fs = std::filesystem;
  const fs::path target(path_);
  const fs::path folder = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(fmt::format("--out {}: folder '{}' does not exist", path_, folder.string()));
  }
  if (fs::is_directory(target, ec)) {
    throw InputError(fmt::format("--out {}: is a folder; give a file name", path_));
  }
  temp_ = fmt::format("{}.tmp-{}", path_, ::getpid());
  file_ = std::fopen(temp_.c_str(), "wb");
  if (file_ == nullptr) {
    throw InputError(fmt::format("--out {}: cannot write in '{}' ({})", path_, folder.string(),
                                 std::strerror(errno)));
  }
}

OutputFile::~OutputFile() {
  if (file_ != nullptr) {
    std::fclose(file_);
    std::remove(temp_.c_str());
  }
}

void OutputFile::write(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) {
    throw std::runtime_error(fmt::format("writing {}: {}", temp_, std::strerror(errno)));
  }
}

void OutputFile::commit() {
  const bool flushed = std::fflush(file_) == 0;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed || std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int error = errno;
    std::remove(temp_.c_str());
    throw std::runtime_error(fmt::format("writing {}: {}", path_, std::strerror(error)));
  }
}

}  // namespace modalbench

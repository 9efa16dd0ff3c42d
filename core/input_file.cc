#include "core/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

namespace {

// How much one read asks for: large enough that a big file is read in few
// calls, small enough that the cap is checked often.
constexpr std::size_t kChunk = 1 << 16;

// The noun without its article: "trajectory file" of "a trajectory file".
std::string_view bare(std::string_view noun) {
  for (std::string_view article : {"a ", "an "}) {
    if (noun.starts_with(article)) return noun.substr(article.size());
  }
  return noun;
}

}  // namespace

std::string size_text(std::uintmax_t bytes) {
  constexpr std::uintmax_t kKiB = 1 << 10, kMiB = 1 << 20, kGiB = 1 << 30;
  if (bytes >= kGiB && bytes % kGiB == 0) return fmt::format("{} GiB", bytes / kGiB);
  if (bytes >= kMiB && bytes % kMiB == 0) return fmt::format("{} MiB", bytes / kMiB);
  if (bytes >= kKiB && bytes % kKiB == 0) return fmt::format("{} KiB", bytes / kKiB);
  return fmt::format("{} bytes", bytes);
}

InputFile::InputFile(const std::string& path, const InputKind& kind, std::string label)
    : kind_(kind), label_(label.empty() ? printable(path) : std::move(label)) {
  // What the path is, from stat alone: a FIFO is not opened (it could
  // block), a folder or a device not read (they hang or never end).
  if (const std::string what = non_regular_file_kind(path); !what.empty()) {
    fail(fmt::format("is {}, not {} (a regular file)", what, kind_.noun));
  }
  // O_NONBLOCK: should the path have become a FIFO since, open does not
  // wait for a writer; O_NOCTTY: a terminal does not become ours.
  fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd_ < 0) fail(fmt::format("cannot read ({})", std::strerror(errno)));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    fail(fmt::format("cannot read ({})", std::strerror(errno)));
  }
  if (!S_ISREG(st.st_mode)) {
    fail(fmt::format("is not a regular file, not {} (it changed as it was opened)", kind_.noun));
  }
  size_ = static_cast<std::uintmax_t>(st.st_size);
  if (size_ > kind_.max_bytes) {
    fail(fmt::format("is {} bytes, more than the {} bytes ({}) {} may hold", size_, kind_.max_bytes,
                     size_text(kind_.max_bytes), kind_.noun));
  }
}

InputFile::~InputFile() {
  if (fd_ >= 0) ::close(fd_);
}

void InputFile::fail(std::string_view what) const {
  throw InputError(fmt::format("{}: {}", label_, what));
}

void InputFile::count(std::size_t n) {
  consumed_ += n;
  if (consumed_ > kind_.max_bytes) {
    fail(fmt::format("holds more than the {} bytes ({}) {} may hold (it grew as it was read)",
                     kind_.max_bytes, size_text(kind_.max_bytes), kind_.noun));
  }
}

std::size_t InputFile::read_some(char* buffer, std::size_t n) {
  for (;;) {
    const ssize_t got = ::read(fd_, buffer, n);
    if (got >= 0) {
      count(static_cast<std::size_t>(got));
      return static_cast<std::size_t>(got);
    }
    if (errno != EINTR) {
      fail(fmt::format("cannot read ({})", std::strerror(errno)));
    }
  }
}

std::size_t InputFile::pread_some(char* buffer, std::size_t n, std::uintmax_t offset) {
  std::size_t done = 0;
  while (done < n) {
    const ssize_t got = ::pread(fd_, buffer + done, n - done, static_cast<off_t>(offset + done));
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      fail(fmt::format("cannot read ({})", std::strerror(errno)));
    }
    done += static_cast<std::size_t>(got);
  }
  return done;
}

std::string InputFile::read_all() {
  try {
    std::string text = buffer_.substr(buffer_at_);
    buffer_.clear();
    buffer_at_ = scanned_ = 0;
    // The size fstat gave, and one chunk more to see the end (or growth).
    text.reserve(static_cast<std::size_t>(size_) + kChunk);
    char chunk[kChunk];
    for (;;) {
      const std::size_t got = read_some(chunk, sizeof chunk);
      if (got == 0) break;
      text.append(chunk, got);
    }
    at_end_ = true;
    return text;
  } catch (const std::bad_alloc&) {
    fail(fmt::format("not enough memory to read this {} of {} bytes", bare(kind_.noun), size_));
  }
}

bool InputFile::next_line(std::string& line) {
  try {
    for (;;) {
      // The search goes on where the last one ended: linear in a long line.
      const std::size_t nl = buffer_.find('\n', std::max(buffer_at_, scanned_));
      if (nl != std::string::npos || (at_end_ && buffer_at_ < buffer_.size())) {
        const std::size_t end = nl == std::string::npos ? buffer_.size() : nl;
        line.assign(buffer_, buffer_at_, end - buffer_at_);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        buffer_at_ = nl == std::string::npos ? buffer_.size() : nl + 1;
        scanned_ = buffer_at_;
        ++line_number_;
        return true;
      }
      if (at_end_) return false;
      // Keep only what is not yet a line, so that a long file is read in
      // linear time and memory bounded by its longest line.
      buffer_.erase(0, buffer_at_);
      buffer_at_ = 0;
      const std::size_t old = buffer_.size();
      scanned_ = old;
      buffer_.resize(old + kChunk);
      const std::size_t got = read_some(buffer_.data() + old, kChunk);
      buffer_.resize(old + got);
      if (got == 0) at_end_ = true;
    }
  } catch (const std::bad_alloc&) {
    fail(fmt::format("not enough memory to read line {} of this {}", line_number_ + 1,
                     bare(kind_.noun)));
  }
}

std::string InputFile::tail(std::size_t n) {
  const std::uintmax_t from = size_ > n ? size_ - n : 0;
  std::string text(static_cast<std::size_t>(size_ - from), '\0');
  text.resize(pread_some(text.data(), text.size(), from));
  return text;
}

std::string InputFile::head(std::size_t n) {
  std::string text(static_cast<std::size_t>(std::min<std::uintmax_t>(size_, n)), '\0');
  text.resize(pread_some(text.data(), text.size(), 0));
  return text;
}

std::string read_input_file(const std::string& path, const InputKind& kind, std::string label) {
  return InputFile(path, kind, std::move(label)).read_all();
}

std::string last_log_line(const std::string& path) {
  constexpr std::size_t kTailBytes = 64 << 10;
  std::string text;
  try {
    text = InputFile(path, input_kinds::kLog).tail(kTailBytes);
  } catch (const InputError&) {
    return "";
  }
  std::size_t end = text.size();
  while (end > 0) {
    const std::size_t nl = text.rfind('\n', end - 1);
    const std::size_t start = nl == std::string::npos ? 0 : nl + 1;
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!trim(line).empty()) return line;
    if (nl == std::string::npos) break;
    end = nl;
  }
  return "";
}

TextPosition position_of(std::string_view text, std::size_t offset) {
  TextPosition p;
  offset = std::min(offset, text.size());
  for (std::size_t i = 0; i < offset; ++i) {
    if (text[i] == '\n') {
      ++p.line;
      p.column = 1;
    } else {
      ++p.column;
    }
  }
  return p;
}

}  // namespace modalbench

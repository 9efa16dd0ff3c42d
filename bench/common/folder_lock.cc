#include "bench/common/folder_lock.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include <fmt/format.h>

#include "core/error.h"
#include "core/parse.h"

namespace modalbench {

namespace fs = std::filesystem;

namespace {

struct flock whole_file(short type) {
  struct flock l {};
  l.l_type = type;
  l.l_whence = SEEK_SET;
  l.l_start = 0;
  l.l_len = 0;
  return l;
}

// What the holder wrote into the lock file ("sweep"), or "" when unreadable.
std::string holder_kind(int fd) {
  char text[64] = {};
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return "";
  std::string s(text, static_cast<std::size_t>(n));
  const auto space = s.find(' ');
  const auto end = s.find('\n');
  if (space == std::string::npos || end == std::string::npos || end < space) return "";
  return printable(s.substr(space + 1, end - space - 1));
}

// Throws the one-line error of a folder another process holds, if it does.
void throw_if_held(int fd, const fs::path& folder) {
  struct flock probe = whole_file(F_WRLCK);
  if (::fcntl(fd, F_GETLK, &probe) != 0 || probe.l_type == F_UNLCK) return;
  const std::string kind = holder_kind(fd);
  throw InputError(fmt::format(
      "{}: is being written by another modalbench process (pid {}{}): one writer per results "
      "folder; wait for it to end, or choose another folder",
      printable(folder.string()), probe.l_pid, kind.empty() ? "" : ", " + kind));
}

// Whether the open file `fd` is still the one at `path` (a lock file moved
// away, with its folder renamed, is another folder's lock).
bool same_file(int fd, const fs::path& path) {
  struct stat open_file {
  }, named{};
  return ::fstat(fd, &open_file) == 0 && ::stat(path.c_str(), &named) == 0 &&
         open_file.st_dev == named.st_dev && open_file.st_ino == named.st_ino;
}

}  // namespace

FolderLock::FolderLock(fs::path folder, std::string_view what) : folder_(std::move(folder)) {
  const std::string shown = printable(folder_.string());
  std::error_code ec;
  if (fs::exists(folder_, ec) && !fs::is_directory(folder_, ec)) {
    throw InputError(fmt::format("{}: is not a folder", shown));
  }
  made_ = !fs::exists(folder_, ec);
  // A writer that moved the lock file with its folder (a merge's rename)
  // leaves the name free: the lock is taken again on the file now there.
  for (int attempt = 0; attempt < 10; ++attempt) {
    fs::create_directories(folder_, ec);
    if (ec) throw InputError(fmt::format("{}: cannot make this folder ({})", shown, ec.message()));
    const fs::path path = folder_ / kFolderLockName;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0) {
      if (errno == ENOENT) continue;  // the folder was renamed away meanwhile
      throw InputError(fmt::format("{}: cannot write its lock file {} ({})", shown, kFolderLockName,
                                   std::strerror(errno)));
    }
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      fd_ = -1;
      throw InputError(
          fmt::format("{}: its lock file {} is not a regular file", shown, kFolderLockName));
    }
    struct flock lock = whole_file(F_WRLCK);
    if (::fcntl(fd_, F_SETLK, &lock) != 0) {
      const int error = errno;
      try {
        throw_if_held(fd_, folder_);
      } catch (...) {
        ::close(fd_);
        fd_ = -1;
        throw;
      }
      ::close(fd_);
      fd_ = -1;
      if (error == EACCES || error == EAGAIN) continue;  // released meanwhile: try again
      throw InputError(
          fmt::format("{}: cannot lock {} ({})", shown, kFolderLockName, std::strerror(error)));
    }
    if (!same_file(fd_, path)) {
      ::close(fd_);
      fd_ = -1;
      continue;
    }
    const std::string text = fmt::format("{} {}\n", ::getpid(), what);
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, text.data(), text.size(), 0) < 0) {
      // The pid is also what F_GETLK reports: the lock holds without the text.
    }
    return;
  }
  throw InputError(
      fmt::format("{}: its lock file keeps being replaced: another process is renaming this "
                  "folder; try again",
                  shown));
}

FolderLock::~FolderLock() {
  if (fd_ < 0) return;
  if (made_ && empty_but_lock(folder_)) {
    // Removed while still locked: a writer that opens the name meanwhile
    // is refused, and one that comes after makes the folder anew.
    std::error_code ec;
    fs::remove(folder_ / kFolderLockName, ec);
    fs::remove(folder_, ec);
  }
  ::close(fd_);  // releases the lock
}

void FolderLock::move_into(const fs::path& folder) {
  fs::rename(folder_ / kFolderLockName, folder / kFolderLockName);
}

void FolderLock::move_back(const fs::path& folder) {
  std::error_code ec;
  fs::rename(folder / kFolderLockName, folder_ / kFolderLockName, ec);
}

void refuse_if_locked(const fs::path& folder) {
  const fs::path path = folder / kFolderLockName;
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return;
  }
  try {
    throw_if_held(fd, folder);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

bool empty_but_lock(const fs::path& folder) {
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->path().filename() != kFolderLockName) return false;
  }
  return true;
}

}  // namespace modalbench

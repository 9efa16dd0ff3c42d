// One writer per results folder: an advisory lock on a file inside it,
// taken by a sweep, a resume, a merge (on its output) and `score --out`
// into a sweep for as long as they write the folder. It is an fcntl record
// lock, owned by the process that took it: the kernel releases it when that
// process ends, however it ends, so a killed writer never leaves a stale
// lock; and it is not inherited by fork(), so a job process still running
// after its sweep died holds nothing.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace modalbench {

/// The lock file's name inside a results folder. It stays when the lock is
/// released (removing it would let two writers lock two different files).
inline constexpr const char* kFolderLockName = ".modalbench-lock";

class FolderLock {
 public:
  /// Makes `folder` (and its parents) if missing and locks it for `what`
  /// ("sweep", "merge", "score --out"), recorded in the lock file for the
  /// message another writer gets. A folder it made is removed again when
  /// the lock is released with nothing written in it. Throws InputError, naming the folder and
  /// the pid that holds it, when another process holds the lock, and when
  /// the folder cannot be made or the lock file cannot be written.
  FolderLock(std::filesystem::path folder, std::string_view what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// Moves the lock file, still locked, into `folder` (a staging folder
  /// about to be renamed onto the locked one), so that the folder renamed
  /// into place is locked from its first moment.
  void move_into(const std::filesystem::path& folder);
  /// Undoes move_into(`folder`) when that folder was not renamed into
  /// place after all, so the locked folder keeps its lock file.
  void move_back(const std::filesystem::path& folder);

 private:
  std::filesystem::path folder_;
  int fd_ = -1;
  bool made_ = false;  ///< the folder did not exist
};

/// Throws InputError, as FolderLock does, when another process holds the
/// lock of `folder`; does nothing (and creates nothing) when the folder or
/// its lock file does not exist or no one holds it. For a folder a command
/// reads or refuses without writing it.
void refuse_if_locked(const std::filesystem::path& folder);

/// Whether the folder `folder` holds nothing but (perhaps) its lock file:
/// an empty folder, for the checks of a folder to write into.
bool empty_but_lock(const std::filesystem::path& folder);

}  // namespace modalbench

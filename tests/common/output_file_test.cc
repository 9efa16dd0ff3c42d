// Tests bench/common/output_file: an OutputFile appears whole or not at all
// (committed, abandoned, failed on a full disk, refused in a read-only or
// missing folder, killed), an existing file is replaced only by a whole
// one, and a StagingFolder is renamed onto its target or removed, with what
// killed runs left cleared; an OutputFolder replaces only an earlier output
// of its kind as the tool wrote it; staging and temporary names fit in 255
// bytes.
#include "bench/common/output_file.h"
#include "bench/common/output_folder.h"

#include <fcntl.h>
#include <linux/capability.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "tests/common/child.h"

namespace modalbench {
namespace {

namespace fs = std::filesystem;
using testing::in_child;
using testing::names_in;
using testing::TestFolder;
using testing::text_of;
using testing::write_text;

using Names = std::set<std::string>;

/// What constructing an OutputFile on `path` threw ("" if nothing).
std::string refusal(const std::string& path, const std::string& option = "--out") {
  try {
    OutputFile out(path, option);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// Drops the capabilities that let root write where permissions forbid it,
/// so that a read-only folder is read-only to this process too.
bool drop_permission_override() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[2]{};
  if (::syscall(SYS_capget, &header, data) != 0) return false;
  for (const int cap : {CAP_DAC_OVERRIDE, CAP_DAC_READ_SEARCH}) {
    data[cap / 32].effective &= ~(1u << (cap % 32));
  }
  return ::syscall(SYS_capset, &header, data) == 0;
}

/// True when files can be created unnamed (O_TMPFILE) in `folder`.
bool has_unnamed_files(const fs::path& folder) {
  const int fd = ::open(folder.c_str(), O_TMPFILE | O_WRONLY, 0600);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

// A committed file holds everything written, under its name alone; before
// the commit nothing is at the target.
TEST(OutputFileTest, CommitMakesTheWholeFileAppear) {
  const TestFolder folder;
  const std::string path = (folder / "summary.csv").string();
  {
    OutputFile out(path);
    out.write("a,b\n");
    out.write("1,2\n");
    EXPECT_FALSE(fs::exists(path));
    out.commit();
  }
  EXPECT_EQ(names_in(folder.path()), Names{"summary.csv"});
  EXPECT_EQ(text_of(path), "a,b\n1,2\n");
}

// A committed file has the permissions of any file the process creates,
// 0666 less the umask (the results are read by other users and tools).
TEST(OutputFileTest, CommittedFileHasTheUsualPermissions) {
  const TestFolder folder;
  const std::string path = (folder / "summary.csv").string();
  const mode_t old = ::umask(027);
  {
    OutputFile out(path);
    out.write("a\n");
    out.commit();
  }
  ::umask(old);
  EXPECT_EQ(fs::status(path).permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
}

// A write abandoned by an exception before its commit leaves nothing, not
// even its temporary.
TEST(OutputFileTest, AbandonedWriteLeavesNothing) {
  const TestFolder folder;
  try {
    OutputFile out((folder / "summary.csv").string());
    out.write("a,b\n");
    throw std::runtime_error("the sweep failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(names_in(folder.path()), Names{});
}

// An existing file stays as it was while its replacement is written and
// when that is abandoned; a commit replaces it whole.
TEST(OutputFileTest, ExistingFileIsReplacedOnlyByAWholeOne) {
  const TestFolder folder;
  const std::string path = (folder / "summary.csv").string();
  write_text(path, "old\n");
  {
    OutputFile out(path);
    out.write("new, half written");
    EXPECT_EQ(text_of(path), "old\n");
  }
  EXPECT_EQ(names_in(folder.path()), Names{"summary.csv"});
  EXPECT_EQ(text_of(path), "old\n");
  OutputFile out(path);
  out.write("new\n");
  out.commit();
  EXPECT_EQ(names_in(folder.path()), Names{"summary.csv"});
  EXPECT_EQ(text_of(path), "new\n");
}

// A write that fails for want of room (a file size limit stands in for a
// full disk) throws and leaves the existing file as it was and no
// temporary.
TEST(OutputFileTest, WriteOnAFullDiskThrowsAndLeavesNothing) {
  const TestFolder folder;
  const std::string path = (folder / "trajectory.csv").string();
  write_text(path, "old\n");
  const testing::ChildEnd end = in_child([&] {
    std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead
    const rlimit limit{4096, 4096};
    if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) return std::string("setrlimit failed");
    try {
      OutputFile out(path);
      out.write(std::string(1 << 20, 'x'));
      out.commit();
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  });
  EXPECT_TRUE(end.exited_zero());
  EXPECT_TRUE(end.said.starts_with("writing ")) << end.said;
  EXPECT_NE(end.said.find(std::strerror(EFBIG)), std::string::npos) << end.said;
  EXPECT_EQ(names_in(folder.path()), Names{"trajectory.csv"});
  EXPECT_EQ(text_of(path), "old\n");
}

// A folder that cannot be written is refused when the file is opened, before
// any work, with an InputError naming the option, and nothing is left.
TEST(OutputFileTest, ReadOnlyFolderIsRefusedNamingTheOption) {
  const TestFolder folder;
  const fs::path locked = folder / "locked";
  fs::create_directory(locked);
  fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
  const std::string path = (locked / "out.csv").string();
  const testing::ChildEnd end = in_child([&] {
    if (::geteuid() == 0 && !drop_permission_override()) return std::string("capset failed");
    return refusal(path, "--csv");
  });
  fs::permissions(locked, fs::perms::owner_all);
  EXPECT_TRUE(end.exited_zero());
  EXPECT_EQ(end.said, fmt::format("--csv {}: cannot write in '{}' ({})", path, locked.string(),
                                  std::strerror(EACCES)));
  EXPECT_EQ(names_in(locked), Names{});
}

// A folder that does not exist is an InputError naming it.
TEST(OutputFileTest, MissingFolderIsRefused) {
  const TestFolder folder;
  const fs::path missing = folder / "missing";
  const std::string path = (missing / "out.csv").string();
  EXPECT_EQ(refusal(path),
            fmt::format("--out {}: folder '{}' does not exist", path, missing.string()));
  EXPECT_FALSE(fs::exists(missing));
}

// A target that is a folder or a FIFO is refused and left as it is (the
// rename would replace a FIFO, which a user may have given to read the
// output from).
TEST(OutputFileTest, FolderOrFifoTargetIsRefusedAndKept) {
  const TestFolder folder;
  const std::string dir = (folder / "results").string();
  fs::create_directory(dir);
  EXPECT_EQ(refusal(dir), fmt::format("--out {}: is a folder; give a file name", dir));
  const std::string fifo = (folder / "pipe").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_EQ(refusal(fifo),
            fmt::format("--out {}: is a FIFO (named pipe), not a file: give a file name", fifo));
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_EQ(names_in(folder.path()), (Names{"pipe", "results"}));
}

// A writer killed before its commit (no destructor runs) leaves nothing
// where the file system has unnamed files, and elsewhere nothing once the
// next writer of that path has opened it (guards: a job its pool kills, at
// its time-out or when the sweep fails, leaving a temporary in the results).
TEST(OutputFileTest, KilledWriterLeavesNothing) {
  const TestFolder folder;
  const std::string path = (folder / "trajectory.csv").string();
  const testing::ChildEnd end = in_child([&] {
    OutputFile out(path);
    out.write(std::string(1 << 16, 'x'));
    std::raise(SIGKILL);
    return std::string();
  });
  ASSERT_TRUE(WIFSIGNALED(end.status));
  EXPECT_FALSE(fs::exists(path));
  if (has_unnamed_files(folder.path())) {
    EXPECT_EQ(names_in(folder.path()), Names{});
  }
  OutputFile out(path);
  out.write("whole\n");
  out.commit();
  EXPECT_EQ(names_in(folder.path()), Names{"trajectory.csv"});
  EXPECT_EQ(text_of(path), "whole\n");
}

// The temporary of a writer that is still running is not removed by another
// OutputFile of the same path: its commit succeeds.
TEST(OutputFileTest, TemporaryOfALiveWriterIsKept) {
  const TestFolder folder;
  const std::string path = (folder / "summary.csv").string();
  int ready[2];
  int go[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(go), 0);
  const pid_t writer = ::fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    int code = 1;
    try {
      OutputFile out(path);
      out.write("theirs\n");
      char byte = 'r';
      if (::write(ready[1], &byte, 1) == 1 && ::read(go[0], &byte, 1) == 1) {
        out.commit();
        code = 0;
      }
    } catch (const std::exception&) {
      code = 2;
    }
    ::_exit(code);
  }
  char byte = 0;
  ASSERT_EQ(::read(ready[0], &byte, 1), 1);
  { OutputFile ours(path); }  // opened and abandoned while the other writes
  ASSERT_EQ(::write(go[1], &byte, 1), 1);
  int status = 0;
  ::waitpid(writer, &status, 0);
  for (const int fd : {ready[0], ready[1], go[0], go[1]}) ::close(fd);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_EQ(names_in(folder.path()), Names{"summary.csv"});
  EXPECT_EQ(text_of(path), "theirs\n");
}

// A staging folder is ".<name>.<kind>-<pid>" beside its target.
TEST(StagingFolderTest, StagingPathIsBesideTheTarget) {
  EXPECT_EQ(staging_path("runs/report", "partial"),
            fs::path(fmt::format("runs/.report.partial-{}", ::getpid())));
  EXPECT_EQ(staging_path("report", "old"), fs::path(fmt::format("./.report.old-{}", ::getpid())));
}

// A staging folder never committed is removed with what it holds, and the
// target never appears.
TEST(StagingFolderTest, AbandonedFolderLeavesNothing) {
  const TestFolder folder;
  {
    const StagingFolder staging(folder / "report", "partial");
    EXPECT_TRUE(fs::is_directory(staging.path()));
    write_text(staging.path() / "index.html", "<html>");
  }
  EXPECT_EQ(names_in(folder.path()), Names{});
}

// A commit renames the staging folder onto its target, also onto an empty
// folder there.
TEST(StagingFolderTest, CommitRenamesOntoTheTarget) {
  const TestFolder folder;
  const fs::path target = folder / "report";
  fs::create_directory(target);
  {
    StagingFolder staging(target, "partial");
    write_text(staging.path() / "index.html", "<html>");
    staging.commit();
  }
  EXPECT_EQ(names_in(folder.path()), Names{"report"});
  EXPECT_EQ(text_of(target / "index.html"), "<html>");
}

// A commit onto a folder that holds files fails and leaves that folder as it
// was (guards: a user's folder removed to make room).
TEST(StagingFolderTest, CommitDoesNotReplaceAFolderThatHoldsFiles) {
  const TestFolder folder;
  const fs::path target = folder / "report";
  fs::create_directory(target);
  write_text(target / "notes.txt", "mine\n");
  {
    StagingFolder staging(target, "partial");
    write_text(staging.path() / "index.html", "<html>");
    EXPECT_THROW(staging.commit(), fs::filesystem_error);
  }
  EXPECT_EQ(names_in(folder.path()), Names{"report"});
  EXPECT_EQ(names_in(target), Names{"notes.txt"});
  EXPECT_EQ(text_of(target / "notes.txt"), "mine\n");
}

// replace() swaps an earlier folder the caller checked for the new one:
// the old one goes only once the new one is in place, and nothing else
// stays beside the target.
TEST(StagingFolderTest, ReplaceSwapsAnEarlierFolderWhole) {
  const TestFolder folder;
  const fs::path target = folder / "job";
  fs::create_directory(target);
  write_text(target / "status.json", "old\n");
  {
    StagingFolder staging(target, "scoring");
    write_text(staging.path() / "status.json", "new\n");
    EXPECT_EQ(text_of(target / "status.json"), "old\n");  // not yet replaced
    staging.replace();
  }
  EXPECT_EQ(names_in(folder.path()), Names{"job"});
  EXPECT_EQ(names_in(target), Names{"status.json"});
  EXPECT_EQ(text_of(target / "status.json"), "new\n");
}

// The staging folders of killed runs are removed; those of runs still going,
// our own and those of another kind are kept.
TEST(StagingFolderTest, StaleFoldersOfKilledRunsAreRemoved) {
  const TestFolder folder;
  const fs::path target = folder / "report";
  const auto make = [&](std::string_view kind) {
    const fs::path path = staging_path(target, kind);
    fs::create_directory(path);
    return path.filename().string();
  };
  const testing::ChildEnd dead = in_child([&] { return make("partial"); });
  const testing::ChildEnd dead_other_kind = in_child([&] { return make("merging"); });
  ASSERT_TRUE(dead.exited_zero());
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t live = ::fork();
  ASSERT_GE(live, 0);
  if (live == 0) {
    const std::string name = make("partial");
    if (::write(ready[1], name.data(), name.size()) < 0) ::_exit(1);
    ::close(ready[1]);
    for (;;) ::pause();
  }
  ::close(ready[1]);
  const std::string live_name = testing::read_for_a_while(ready[0], 4096);  // to its end
  const std::string own = make("partial");
  remove_stale_staging(target, "partial");
  ::kill(live, SIGKILL);
  ::waitpid(live, nullptr, 0);
  ::close(ready[0]);
  EXPECT_EQ(names_in(folder.path()), (Names{live_name, own, dead_other_kind.said}));
}

// A staging-named folder that holds files and no staging marker is not the
// tool's: it is kept.
TEST(StagingFolderTest, AFolderOnlyNamedLikeStagingIsKept) {
  const TestFolder folder;
  const fs::path target = folder / "report";
  const testing::ChildEnd dead = in_child([&] {
    const fs::path path = staging_path(target, "partial");
    fs::create_directories(path);
    write_text(path / "thesis.tex", "mine\n");
    return path.filename().string();
  });
  ASSERT_TRUE(dead.exited_zero()) << dead.said;
  remove_stale_staging(target, "partial");
  EXPECT_EQ(text_of(folder / dead.said / "thesis.tex"), "mine\n");
}

// Temporary and staging names of a 255-byte name fit in 255 bytes, stay
// apart for two names that differ only at the end, and work.
TEST(StagingFolderTest, LongNamesFit) {
  const TestFolder folder;
  const std::string a(255, 'a');
  const std::string b = std::string(254, 'a') + "b";
  for (const char* kind : {"partial", "old"}) {
    EXPECT_LE(staging_path(folder / a, kind).filename().string().size(), kMaxNameBytes);
    EXPECT_NE(staging_path(folder / a, kind), staging_path(folder / b, kind));
  }
  EXPECT_EQ(fitting_name("short", 10), "short");
  EXPECT_EQ(fitting_name(a, 40).size(), 40u);
  OutputFile out((folder / a).string());
  out.write("x\n");
  out.commit();
  {
    OutputFolder report((folder / b).string(), "report");
    write_text(report.path() / "README.md", "# report\n");
    report.commit();
  }
  EXPECT_EQ(names_in(folder.path()), (Names{a, b}));
  EXPECT_EQ(text_of(folder / a), "x\n");
  EXPECT_EQ(text_of(folder / b / "README.md"), "# report\n");
}

// Builds an output of `kind` at `target` holding `files` (path, text).
void make_output(const fs::path& target, const std::string& kind,
                 const std::vector<std::pair<std::string, std::string>>& files) {
  OutputFolder out(target.string(), kind);
  for (const auto& [rel, text] : files) {
    fs::create_directories((out.path() / rel).parent_path());
    write_text(out.path() / rel, text);
  }
  out.commit();
}

/// What check_output_folder threw ("" if nothing).
std::string folder_refusal(const fs::path& target, const std::string& kind) {
  try {
    check_output_folder(target.string(), kind);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// An earlier output of the same kind, as written, is replaced whole: what
// the new one does not write is gone, nothing is left beside it.
TEST(OutputFolderTest, AnEarlierOutputIsReplacedWhole) {
  const TestFolder folder;
  const fs::path target = folder / "report";
  make_output(target, "report", {{"README.md", "old\n"}, {"data/old.csv", "1\n"}});
  EXPECT_EQ(folder_refusal(target, "report"), "");
  make_output(target, "report", {{"README.md", "new\n"}});
  EXPECT_EQ(names_in(folder.path()), Names{"report"});
  EXPECT_EQ(names_in(target), (Names{kOutputMarker, "README.md"}));
  EXPECT_EQ(text_of(target / "README.md"), "new\n");
}

// A new folder and an empty one are used; '.', '..', a file, a missing
// parent and a link are refused.
TEST(OutputFolderTest, NewOrEmptyIsUsedAndNonFoldersRefused) {
  const TestFolder folder;
  fs::create_directory(folder / "empty");
  make_output(folder / "empty", "compare", {{"compare.md", "x\n"}});
  make_output(folder / "new/", "compare", {{"compare.md", "x\n"}});
  EXPECT_EQ(text_of(folder / "new" / "compare.md"), "x\n");
  write_text(folder / "file", "mine\n");
  fs::create_directory_symlink(folder / "empty", folder / "link");
  for (const auto& [target, why] :
       std::vector<std::pair<fs::path, std::string>>{{".", "not '', '.' or '..'"},
                                                     {"a/../..", "not '', '.' or '..'"},
                                                     {folder / "file", "is a file"},
                                                     {folder / "no" / "such", "does not exist"},
                                                     {folder / "link", "symbolic link"}}) {
    const std::string e = folder_refusal(target, "compare");
    EXPECT_NE(e.find(why), std::string::npos) << target << ": " << e;
  }
  EXPECT_EQ(text_of(folder / "file"), "mine\n");
}

// A file the tool did not write, one edited since, a marker of another kind
// or none: refused, naming the folder and the first such file, and every
// file left as it was.
TEST(OutputFolderTest, AnythingElseIsRefusedNamingTheFirstForeignFile) {
  const TestFolder folder;
  const fs::path target = folder / "report";
  make_output(target, "report", {{"README.md", "ours\n"}, {"data/a.csv", "1\n"}});
  write_text(target / "data" / "raw.csv", "mine\n");
  write_text(target / "thesis.tex", "mine\n");
  std::string e = folder_refusal(target, "report");
  EXPECT_NE(e.find(target.string() + ": holds data/raw.csv, which modalbench report did not write"),
            std::string::npos)
      << e;
  EXPECT_THROW(make_output(target, "report", {{"README.md", "new\n"}}), InputError);
  EXPECT_EQ(text_of(target / "thesis.tex"), "mine\n");
  EXPECT_EQ(text_of(target / "data" / "raw.csv"), "mine\n");
  EXPECT_EQ(text_of(target / "README.md"), "ours\n");
  EXPECT_EQ(names_in(folder.path()), Names{"report"});

  fs::remove(target / "thesis.tex");
  fs::remove(target / "data" / "raw.csv");
  write_text(target / "README.md", "edited\n");
  e = folder_refusal(target, "report");
  EXPECT_NE(e.find("holds README.md, changed since"), std::string::npos) << e;
  write_text(target / "README.md", "ours\n");
  EXPECT_EQ(folder_refusal(target, "report"), "");
  e = folder_refusal(target, "compare");
  EXPECT_NE(e.find("is a modalbench report output, not a modalbench compare's"), std::string::npos)
      << e;
  fs::remove(target / kOutputMarker);
  e = folder_refusal(target, "report");
  EXPECT_NE(e.find("holds README.md and is no earlier modalbench report's output"),
            std::string::npos)
      << e;
}

// A failure while the new folder is built, or once the old one is moved
// aside, leaves the old one as it was and nothing beside it.
TEST(OutputFolderTest, AFailureLeavesTheOldOutputAsItWas) {
  const TestFolder folder;
  const fs::path target = folder / "frf";
  make_output(target, "frf", {{"frf.csv", "old\n"}});
  for (const char* stage : {"output=build", "output=swap"}) {
    const testing::ChildEnd child = in_child([&] {
      ::setenv("MODALBENCH_TEST_FAULT", stage, 1);
      make_output(target, "frf", {{"frf.csv", "new\n"}});
      return std::string("committed");
    });
    EXPECT_NE(child.said.find("threw: test fault"), std::string::npos) << child.said;
    EXPECT_EQ(names_in(folder.path()), Names{"frf"}) << stage;
    EXPECT_EQ(text_of(target / "frf.csv"), "old\n") << stage;
    EXPECT_EQ(folder_refusal(target, "frf"), "") << stage;
  }
  // An unwritable parent: the staging folder cannot be made.
  const testing::ChildEnd child = in_child([&] {
    ::chmod(folder.path().c_str(), 0555);
    if (!drop_permission_override()) return std::string("threw: no capabilities to drop");
    make_output(target, "frf", {{"frf.csv", "new\n"}});
    return std::string("committed");
  });
  ::chmod(folder.path().c_str(), 0755);
  EXPECT_NE(child.said.find("threw: "), std::string::npos) << child.said;
  EXPECT_EQ(names_in(folder.path()), Names{"frf"});
  EXPECT_EQ(text_of(target / "frf.csv"), "old\n");
}

// A commit killed between moving the old output aside and renaming the new
// one in: the next run puts the old one back before it starts.
TEST(OutputFolderTest, AKilledSwapIsPutBack) {
  const TestFolder folder;
  const fs::path target = folder / "stability";
  make_output(target, "stability", {{"stability.json", "{}\n"}});
  const testing::ChildEnd dead = in_child([&] {
    const fs::path aside = staging_path(target, "old");
    fs::rename(target, aside);
    return aside.filename().string();
  });
  ASSERT_TRUE(dead.exited_zero()) << dead.said;
  ASSERT_FALSE(fs::exists(target));
  {
    const OutputFolder again(target.string(), "stability");  // abandoned
  }
  EXPECT_EQ(names_in(folder.path()), Names{"stability"});
  EXPECT_EQ(text_of(target / "stability.json"), "{}\n");
}

}  // namespace
}  // namespace modalbench

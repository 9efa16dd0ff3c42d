// Reading a file a user gives or a results folder holds, safely: only a
// regular file is opened for its contents (a FIFO, a device, a socket or a
// folder is refused without blocking), no file is read past the cap of its
// kind, and every failure is an InputError naming the file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace modalbench {

/// What a kind of input file is called in messages and how large one may
/// be. The caps are generous for real data (docs/results-format.md, "Input
/// limits") and only there so that a file far past any real size is refused
/// at once instead of read until memory runs out.
struct InputKind {
  std::string_view noun;     ///< "a trajectory file"
  std::uintmax_t max_bytes;  ///< the cap
};

namespace input_kinds {
inline constexpr std::uintmax_t kMiB = 1ull << 20;
/// A scenario or sweep file (TOML): a page of text.
inline constexpr InputKind kScenario{"a scenario file", 1 * kMiB};
inline constexpr InputKind kSweep{"a sweep file", 1 * kMiB};
/// A record of a results folder (manifest, status, metrics, summary.json,
/// frf.json, stability.json, report.json, compare.json).
inline constexpr InputKind kRecord{"a results record", 256 * kMiB};
/// An external engine's declaration (engines/<name>/engine.toml).
inline constexpr InputKind kEngine{"an engine declaration", 1 * kMiB};
/// Google Benchmark's JSON, as modalbench-bench writes it.
inline constexpr InputKind kBenchmark{"a benchmark results file", 256 * kMiB};
/// A trajectory (a job's trajectory.csv, or one `score` reads).
inline constexpr InputKind kTrajectory{"a trajectory file", 4096 * kMiB};
/// A table a stage wrote (frf.csv).
inline constexpr InputKind kTable{"a results table", 256 * kMiB};
/// A log a job or a child process wrote: only its end is read, whatever
/// its size.
inline constexpr InputKind kLog{"a log file", ~std::uintmax_t{0}};
}  // namespace input_kinds

/// "1 MiB", "4 GiB": a cap as the messages and docs state it.
std::string size_text(std::uintmax_t bytes);

/// An input file, open for reading. The constructor refuses (InputError)
/// anything that is not a regular file (checked with stat before the open,
/// and with fstat on what was opened, O_NONBLOCK so that a FIFO that
/// appeared in between is never waited on), a file that cannot be opened
/// (with strerror) and one larger than its kind's cap. Messages start with
/// `label` (the path shown printable, unless given, e.g. "--trajectory F").
class InputFile {
 public:
  InputFile(const std::string& path, const InputKind& kind, std::string label = "");
  ~InputFile();
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  /// The file's contents, whole (refused past the cap, should it grow).
  std::string read_all();
  /// The next line without its '\n' (and without a '\r' before it), or
  /// false at the end; a last line without '\n' is a line. Counts lines.
  bool next_line(std::string& line);
  /// The number of the line next_line returned last, from 1.
  std::size_t line_number() const { return line_number_; }
  /// At most the last `n` bytes of the file (its size as fstat gave it).
  std::string tail(std::size_t n);
  /// At most the first `n` bytes.
  std::string head(std::size_t n);

  std::uintmax_t size() const { return size_; }
  const std::string& label() const { return label_; }
  /// Throws InputError "<label>: <what>".
  [[noreturn]] void fail(std::string_view what) const;

 private:
  std::size_t read_some(char* buffer, std::size_t n);
  std::size_t pread_some(char* buffer, std::size_t n, std::uintmax_t offset);
  void count(std::size_t n);

  int fd_ = -1;
  InputKind kind_;
  std::string label_;
  std::uintmax_t size_ = 0;
  std::uintmax_t consumed_ = 0;  ///< bytes read so far, against the cap
  std::string buffer_;           ///< read, not yet returned as a line
  std::size_t buffer_at_ = 0;    ///< where the next line starts
  std::size_t scanned_ = 0;      ///< searched for '\n' up to here
  bool at_end_ = false;
  std::size_t line_number_ = 0;
};

/// The whole of the regular file `path`, checked as InputFile does.
std::string read_input_file(const std::string& path, const InputKind& kind, std::string label = "");

/// The last line of the log `path` that is not blank, read from its last
/// 64 KiB only; "" when it has none or is not a regular file that can be read.
std::string last_log_line(const std::string& path);

/// A 1-based line and column of byte `offset` in `text`, for messages.
struct TextPosition {
  std::size_t line = 1, column = 1;
};
TextPosition position_of(std::string_view text, std::size_t offset);

}  // namespace modalbench

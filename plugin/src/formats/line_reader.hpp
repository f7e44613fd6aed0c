// Line-oriented reading of plain or gzip-compressed text files (detected by content, not
// name), keeping the line number for messages.
#pragma once

#include <memory>
#include <string>

namespace apvt {

class LineReader {
 public:
  LineReader();
  ~LineReader();
  LineReader(const LineReader &) = delete;
  LineReader &operator=(const LineReader &) = delete;
  bool open(const std::string &path);
  /// Reads `text` instead of a file (plain text only), named `name` in messages: the readers'
  /// in-memory entry point, for fuzzing and for tests that build a file in a string.
  void open_text(const std::string &name, std::string text);
  /// Next line without the trailing newline / CR; false at end of file.
  bool next(std::string &line);
  /// Gives back the line next() just returned (a record reader that read one line too far):
  /// the following next() returns it again, and line_number() stays that line's.
  void unread(std::string line) {
    pending_ = std::move(line);
    has_pending_ = true;
  }
  long line_number() const { return line_no_; }
  const std::string &path() const { return path_; }
  /// True when reading stopped on an error (e.g. a truncated .gz) rather than at the end:
  /// next() returns false in both cases and the readers must tell the user which one it was.
  bool failed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  long line_no_ = 0;
  std::string pending_;
  bool has_pending_ = false;
};

}  // namespace apvt

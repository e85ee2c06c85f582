#pragma once
/// Splits a child's byte stream into lines for prefixing. '\n', "\r\n" and a lone '\r' (a status
/// line redrawn in place) each end a line; a line longer than max_line_bytes is cut into pieces so
/// one process cannot grow the launcher's memory without bound.

#include <cstddef>
#include <string>
#include <string_view>

namespace exo::launch {

class LineSplitter {
 public:
  static constexpr std::size_t kDefaultMaxLineBytes = 64 * 1024;

  explicit LineSplitter(std::size_t max_line_bytes = kDefaultMaxLineBytes) : max_line_bytes_(max_line_bytes) {}

  /// Calls on_line(std::string_view) for every line completed by `bytes` (terminator removed).
  template <class OnLine>
  void feed(std::string_view bytes, OnLine&& on_line) {
    for (const char c : bytes) {
      if (c == '\n' && after_cr_) {  // the '\n' of "\r\n": the line was already emitted
        after_cr_ = false;
        continue;
      }
      after_cr_ = c == '\r';
      if (c == '\n' || c == '\r') {
        on_line(std::string_view(partial_));
        partial_.clear();
        continue;
      }
      partial_.push_back(c);
      if (partial_.size() >= max_line_bytes_) {
        on_line(std::string_view(partial_));
        partial_.clear();
      }
    }
  }

  /// Emits the unterminated rest, if any (at the child's end).
  template <class OnLine>
  void flush(OnLine&& on_line) {
    if (!partial_.empty()) {
      on_line(std::string_view(partial_));
      partial_.clear();
    }
    after_cr_ = false;
  }

  [[nodiscard]] bool has_partial_line() const noexcept { return !partial_.empty(); }

 private:
  std::string partial_;
  std::size_t max_line_bytes_;
  bool after_cr_ = false;
};

}  // namespace exo::launch

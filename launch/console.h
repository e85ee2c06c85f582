#pragma once
/// The launcher's output: every child line is written whole with one write() and a name prefix,
/// "[plant     ] text" (stdout) or "[plant     ]! text" (stderr, to the launcher's stderr);
/// the launcher's own lines use the name "exo-launch". Colour only when asked (or on a TTY).

#include <string>
#include <string_view>

namespace exo::launch {

enum class Stream { out, err };

class Console {
 public:
  static constexpr std::string_view kLauncherName = "exo-launch";

  /// `name_width`: the longest process name (at least kLauncherName's length is used).
  Console(std::size_t name_width, bool color);

  /// A line of process `name`; `color_index` picks its colour. Buffered until flush() (or the
  /// next launcher line), so a burst of output costs one write() per read chunk, not per line.
  void child_line(std::string_view name, std::size_t color_index, Stream stream, std::string_view text);
  /// Writes the buffered child lines.
  void flush();
  /// A launcher status line (stdout).
  void info(std::string_view text);
  /// A launcher warning or error during a run (stderr).
  void warning(std::string_view text);

  [[nodiscard]] bool color() const noexcept { return color_; }

  /// Whether colour should be on for `mode` ("auto", "always", "never"): auto = stdout is a TTY,
  /// TERM is not "dumb" and NO_COLOR is unset.
  static bool color_wanted(std::string_view mode);

 private:
  void append_line(std::string& buffer, std::string_view name, std::string_view color_code, char marker,
                   std::string_view text) const;

  std::size_t name_width_;
  bool color_;
  std::string pending_out_;
  std::string pending_err_;
};

}  // namespace exo::launch

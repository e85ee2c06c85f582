#include "launch/console.h"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace exo::launch {
namespace {

// Red is kept for the stderr marker.
constexpr std::array<std::string_view, 6> kPalette{"\033[36m", "\033[32m", "\033[33m", "\033[34m", "\033[35m",
                                                   "\033[96m"};
constexpr std::string_view kReset = "\033[0m";
constexpr std::string_view kBold = "\033[1m";
constexpr std::string_view kRed = "\033[31m";

/// Writes all of `bytes`; a closed or failing output is ignored (the run must go on).
void write_all(int fd, std::string_view bytes) {
  while (!bytes.empty()) {
    const ssize_t written = ::write(fd, bytes.data(), bytes.size());
    if (written < 0) {
      if (errno == EINTR) {
        continue;
      }
      return;
    }
    bytes.remove_prefix(static_cast<std::size_t>(written));
  }
}

}  // namespace

Console::Console(std::size_t name_width, bool color)
    : name_width_(std::max(name_width, kLauncherName.size())), color_(color) {}

bool Console::color_wanted(std::string_view mode) {
  if (mode == "always") {
    return true;
  }
  if (mode == "never") {
    return false;
  }
  const char* term = std::getenv("TERM");
  return ::isatty(STDOUT_FILENO) == 1 && std::getenv("NO_COLOR") == nullptr &&
         !(term != nullptr && std::strcmp(term, "dumb") == 0);
}

void Console::child_line(std::string_view name, std::size_t color_index, Stream stream, std::string_view text) {
  const bool is_err = stream == Stream::err;
  append_line(is_err ? pending_err_ : pending_out_, name, kPalette[color_index % kPalette.size()], is_err ? '!' : ' ',
              text);
  constexpr std::size_t kFlushBytes = 256 * 1024;  // bounds the buffer between two flushes
  if (pending_out_.size() + pending_err_.size() > kFlushBytes) {
    flush();
  }
}

void Console::flush() {
  write_all(STDOUT_FILENO, pending_out_);
  pending_out_.clear();
  write_all(STDERR_FILENO, pending_err_);
  pending_err_.clear();
}

void Console::info(std::string_view text) {
  flush();
  append_line(pending_out_, kLauncherName, kBold, ' ', text);
  flush();
}

void Console::warning(std::string_view text) {
  flush();
  append_line(pending_err_, kLauncherName, kBold, '!', text);
  flush();
}

void Console::append_line(std::string& buffer, std::string_view name, std::string_view color_code, char marker,
                          std::string_view text) const {
  if (color_) {
    buffer += color_code;
  }
  buffer += '[';
  buffer += name;
  buffer.append(name_width_ > name.size() ? name_width_ - name.size() : 0, ' ');
  buffer += ']';
  if (color_) {
    buffer += kReset;
  }
  if (marker == '!') {  // stderr: "[name]! text"
    if (color_) {
      buffer += kRed;
    }
    buffer += '!';
    if (color_) {
      buffer += kReset;
    }
  }
  buffer += ' ';
  buffer += text;
  buffer += '\n';
}

}  // namespace exo::launch

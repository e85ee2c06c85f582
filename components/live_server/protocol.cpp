#include "live_server/protocol.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <system_error>

namespace exo::live {

namespace {

std::string_view trim(std::string_view s) noexcept {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

int hex_value(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Percent-decodes a path; nullopt on a malformed escape.
std::optional<std::string> percent_decode(std::string_view in) {
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out.push_back(in[i]);
      continue;
    }
    if (i + 2 >= in.size()) return std::nullopt;
    const int hi = hex_value(in[i + 1]);
    const int lo = hex_value(in[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    out.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  return out;
}

}  // namespace

std::optional<std::string_view> choose_subprotocol(std::string_view offered) noexcept {
  while (!offered.empty()) {
    const std::size_t comma = offered.find(',');
    const std::string_view token = trim(offered.substr(0, comma));
    if (token == kSubprotocolWebsocketV1) return kSubprotocolWebsocketV1;
    if (token == kSubprotocolSdkV1) return kSubprotocolSdkV1;
    if (comma == std::string_view::npos) break;
    offered.remove_prefix(comma + 1);
  }
  return std::nullopt;
}

void write_message_data_header(std::byte* out, std::uint32_t subscription_id, std::uint64_t timestamp_ns) noexcept {
  out[0] = std::byte{kOpcodeMessageData};
  for (int i = 0; i < 4; ++i) out[1 + i] = static_cast<std::byte>((subscription_id >> (8 * i)) & 0xFFu);
  for (int i = 0; i < 8; ++i) out[5 + i] = static_cast<std::byte>((timestamp_ns >> (8 * i)) & 0xFFu);
}

StaticFileLookup resolve_static_file(const std::filesystem::path& root, std::string_view target) {
  namespace fs = std::filesystem;
  StaticFileLookup lookup;
  if (root.empty()) return lookup;
  const std::string_view path = target.substr(0, target.find_first_of("?#"));
  if (path.empty() || path.front() != '/') {
    lookup.result = StaticFileLookup::Result::kBadRequest;
    return lookup;
  }
  const std::optional<std::string> decoded = percent_decode(path);
  if (!decoded || decoded->find('\\') != std::string::npos || decoded->find('\0') != std::string::npos) {
    lookup.result = StaticFileLookup::Result::kBadRequest;
    return lookup;
  }
  // Segment by segment: ".." anywhere is refused outright rather than normalised away.
  fs::path relative;
  std::string_view rest(*decoded);
  while (!rest.empty()) {
    const std::size_t slash = rest.find('/');
    const std::string_view segment = rest.substr(0, slash);
    if (segment == "..") {
      lookup.result = StaticFileLookup::Result::kBadRequest;
      return lookup;
    }
    if (!segment.empty() && segment != ".") relative /= fs::path(std::string(segment));
    if (slash == std::string_view::npos) break;
    rest.remove_prefix(slash + 1);
  }
  if (relative.empty() || decoded->back() == '/') relative /= "index.html";

  std::error_code error;
  const fs::path canonical_root = fs::canonical(root, error);
  if (error) return lookup;
  const fs::path candidate = fs::weakly_canonical(canonical_root / relative, error);
  if (error) return lookup;
  // A symlink inside root may still lead out of it: compare the resolved path's prefix.
  const auto [root_end, candidate_it] =
      std::mismatch(canonical_root.begin(), canonical_root.end(), candidate.begin(), candidate.end());
  if (root_end != canonical_root.end()) return lookup;
  if (!fs::is_regular_file(candidate, error) || error) return lookup;
  lookup.result = StaticFileLookup::Result::kFound;
  lookup.file = candidate;
  return lookup;
}

std::string_view content_type_for(const std::filesystem::path& file) {
  struct Entry {
    std::string_view extension;
    std::string_view type;
  };
  static constexpr std::array<Entry, 11> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".htm", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".png", "image/png"},
      {".svg", "image/svg+xml"},
      {".txt", "text/plain; charset=utf-8"},
      {".ico", "image/x-icon"},
      {".wasm", "application/wasm"},
  }};
  std::string extension = file.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const Entry& entry : kTypes) {
    if (extension == entry.extension) return entry.type;
  }
  return "application/octet-stream";
}

}  // namespace exo::live

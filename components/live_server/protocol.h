#pragma once
/// The pure parts of the live server: which WebSocket subprotocol to answer, the Message Data
/// frame layout, and which file a GET path names under the static root. No sockets.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace exo::live {

/// The Foxglove WebSocket protocol's subprotocol names: the ws-protocol specification's name and
/// the Foxglove SDK's. Both carry the same v1 messages.
inline constexpr std::string_view kSubprotocolWebsocketV1 = "foxglove.websocket.v1";
inline constexpr std::string_view kSubprotocolSdkV1 = "foxglove.sdk.v1";

/// The first entry of a Sec-WebSocket-Protocol header value (comma-separated, in the client's
/// order of preference) that the server speaks; nullopt if none.
std::optional<std::string_view> choose_subprotocol(std::string_view offered) noexcept;

/// Message Data (binary opcode 0x01): opcode, subscription id (u32 LE), receive timestamp
/// (u64 LE, ns), payload.
inline constexpr std::uint8_t kOpcodeMessageData = 0x01;
inline constexpr std::size_t kMessageDataHeaderBytes = 1 + 4 + 8;
/// Writes the header into out[0..13) (out must hold kMessageDataHeaderBytes).
void write_message_data_header(std::byte* out, std::uint32_t subscription_id, std::uint64_t timestamp_ns) noexcept;

/// Where a GET target points under `root`, or why not.
struct StaticFileLookup {
  enum class Result { kFound, kNotFound, kBadRequest };
  Result result = Result::kNotFound;
  std::filesystem::path file;  ///< set when kFound
};
/// Resolves an HTTP request target ("/index.html?x=1", "/" -> "/index.html") to a regular file
/// under `root`. Refused: a target not starting with '/', one with a ".." segment, a backslash, a
/// NUL or a %-escape that decodes to one of those (kBadRequest); a file missing, not regular, or a
/// symlink leading outside root (kNotFound). An empty root serves nothing (kNotFound).
StaticFileLookup resolve_static_file(const std::filesystem::path& root, std::string_view target);

/// The Content-Type for a file name by extension (html, js, mjs, css, json, png, svg, txt, ico,
/// wasm); application/octet-stream otherwise.
std::string_view content_type_for(const std::filesystem::path& file);

}  // namespace exo::live

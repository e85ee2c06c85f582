#include "live_server/protocol.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace exo::live {
namespace {

namespace fs = std::filesystem;

TEST(ChooseSubprotocol, AcceptsEitherFoxgloveNameInTheClientsOrder) {
  EXPECT_EQ(choose_subprotocol("foxglove.websocket.v1"), kSubprotocolWebsocketV1);
  EXPECT_EQ(choose_subprotocol("foxglove.sdk.v1"), kSubprotocolSdkV1);
  EXPECT_EQ(choose_subprotocol("mqtt, foxglove.sdk.v1,foxglove.websocket.v1"), kSubprotocolSdkV1);
  EXPECT_EQ(choose_subprotocol(" foxglove.websocket.v1 ,foxglove.sdk.v1"), kSubprotocolWebsocketV1);
}

TEST(ChooseSubprotocol, RefusesAnOfferWithoutOurs) {
  EXPECT_FALSE(choose_subprotocol(""));
  EXPECT_FALSE(choose_subprotocol("mqtt"));
  EXPECT_FALSE(choose_subprotocol("foxglove.websocket.v2, foxglove.websocket"));
  EXPECT_FALSE(choose_subprotocol("xfoxglove.sdk.v1"));
}

TEST(MessageDataHeader, IsOpcodeThenLittleEndianIdAndTimestamp) {
  std::array<std::byte, kMessageDataHeaderBytes> header{};
  write_message_data_header(header.data(), 0x05040302u, 0x0d0c0b0a09080706ull);
  for (std::size_t i = 0; i < header.size(); ++i) {
    EXPECT_EQ(std::to_integer<int>(header[i]), static_cast<int>(i) + 1) << "byte " << i;
  }
}

class StaticFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "exo_static_XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    base_ = pattern;
    root_ = base_ / "www";
    fs::create_directories(root_ / "sub");
    write(root_ / "index.html", "<html></html>");
    write(root_ / "sub" / "index.html", "<html>sub</html>");
    write(root_ / "app.js", "1;");
    write(base_ / "secret.txt", "secret");
    fs::create_symlink(base_ / "secret.txt", root_ / "leak.txt");
  }
  void TearDown() override { fs::remove_all(base_); }
  static void write(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

  fs::path base_;
  fs::path root_;
};

TEST_F(StaticFiles, FindsFilesAndIndexes) {
  using R = StaticFileLookup::Result;
  EXPECT_EQ(resolve_static_file(root_, "/app.js").result, R::kFound);
  EXPECT_EQ(resolve_static_file(root_, "/app.js").file.filename(), "app.js");
  EXPECT_EQ(resolve_static_file(root_, "/").file.filename(), "index.html");
  EXPECT_EQ(resolve_static_file(root_, "/sub/").file, fs::canonical(root_ / "sub" / "index.html"));
  EXPECT_EQ(resolve_static_file(root_, "/app.js?v=3#x").result, R::kFound);
  EXPECT_EQ(resolve_static_file(root_, "/%61pp.js").result, R::kFound);
  EXPECT_EQ(resolve_static_file(root_, "/./app.js").result, R::kFound);
  EXPECT_EQ(resolve_static_file(root_, "/missing.js").result, R::kNotFound);
  EXPECT_EQ(resolve_static_file(root_, "/sub").result, R::kNotFound);  // a folder is not a file
  EXPECT_EQ(resolve_static_file("", "/app.js").result, R::kNotFound);
}

TEST_F(StaticFiles, RefusesTraversalAndNonOriginTargets) {
  using R = StaticFileLookup::Result;
  EXPECT_EQ(resolve_static_file(root_, "/../secret.txt").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/sub/../../secret.txt").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/sub/../app.js").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/%2e%2e/secret.txt").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/%2E%2E%2Fsecret.txt").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/..%5csecret.txt").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/app.js%00.png").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "/%zz").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "app.js").result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, (base_ / "secret.txt").string().substr(1)).result, R::kBadRequest);
  EXPECT_EQ(resolve_static_file(root_, "http://localhost/app.js").result, R::kBadRequest);
  // An absolute path in the target stays under root: //etc/passwd is root/etc/passwd.
  EXPECT_EQ(resolve_static_file(root_, "//etc/passwd").result, R::kNotFound);
  const std::string absolute_target = std::string("/").append((base_ / "secret.txt").string());
  EXPECT_EQ(resolve_static_file(root_, absolute_target).result, R::kNotFound);
  // A symlink leading out of root is not served.
  EXPECT_EQ(resolve_static_file(root_, "/leak.txt").result, R::kNotFound);
}

TEST(ContentType, CoversTheDashboardsFileKinds) {
  EXPECT_EQ(content_type_for("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type_for("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type_for("STYLE.CSS"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type_for("layout.json"), "application/json");
  EXPECT_EQ(content_type_for("logo.png"), "image/png");
  EXPECT_EQ(content_type_for("icon.svg"), "image/svg+xml");
  EXPECT_EQ(content_type_for("blob.bin"), "application/octet-stream");
  EXPECT_EQ(content_type_for("README"), "application/octet-stream");
}

}  // namespace
}  // namespace exo::live

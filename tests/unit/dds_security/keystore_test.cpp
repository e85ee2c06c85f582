// The keystore as a participant loads it: a fresh one serves every role; each way a file can be
// wrong (expired, not yet valid, re-signed by another CA, another role's, another CA's identity,
// missing, a key readable by others) is refused with the file named.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "dds_security/keystore.h"
#include "dds_security/pki.h"
#include "dds_security/roles.h"

namespace {

namespace fs = std::filesystem;
namespace sec = exo::security;
using namespace std::chrono_literals;

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The text of the first <kind>...</kind> block of `xml`, "" if none.
std::string block(const std::string& xml, const std::string& kind) {
  const auto start = xml.find("<" + kind + ">");
  if (start == std::string::npos) return "";
  return xml.substr(start, xml.find("</" + kind + ">", start) - start);
}

/// The message participant_files() throws for `role`, "" if it does not throw.
std::string refusal(const fs::path& keystore, const std::string& role) {
  try {
    (void)sec::participant_files(keystore, role);
  } catch (const sec::SecurityError& e) {
    return e.what();
  }
  return "";
}

class KeystoreTest : public ::testing::Test {
 protected:
  // One keystore pair for the suite: making one is ~20 EC keys and signatures.
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("exo-keystore-test-" + std::to_string(::getpid()));
    fs::remove_all(root_);
    sec::create_keystore(root_ / "main", {});
    sec::create_keystore(root_ / "other", {});
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  /// A copy of the main keystore to spoil.
  fs::path spoilable() {
    const fs::path copy = root_ / ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(copy);
    fs::copy(root_ / "main", copy, fs::copy_options::recursive);
    return copy;
  }

  static fs::path root_;
};
fs::path KeystoreTest::root_;

TEST_F(KeystoreTest, AFreshKeystoreServesEveryRoleAndChecksClean) {
  for (const sec::Role& role : sec::roles) {
    const sec::ParticipantFiles files = sec::participant_files(root_ / "main", role.name);
    EXPECT_EQ(files.certificate, fs::absolute(root_ / "main" / std::string{role.name} / "cert.pem"));
    EXPECT_TRUE(files.identity_ca.is_absolute());
  }
  const auto lines = sec::check_keystore(root_ / "main");
  ASSERT_EQ(lines.size(), 3 + 2 * sec::roles.size());
  for (const auto& line : lines) EXPECT_EQ(line.problem, "") << line.file;
  // A year for the roles, ten for the CAs (from an hour back).
  const auto year_from_now = sec::Clock::now() + 365 * 24h;
  EXPECT_LT(*lines.back().not_after, year_from_now);
  EXPECT_GT(*lines.back().not_after, year_from_now - 2h);
}

TEST_F(KeystoreTest, KeysAreTheOwnersOnlyAndTheCaKeysStayInPrivate) {
  struct stat status {};
  ASSERT_EQ(::stat((root_ / "main" / "controller" / "key.pem").c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0600u);
  ASSERT_EQ(::stat((root_ / "main" / "private").c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0700u);
  EXPECT_TRUE(fs::exists(root_ / "main" / "private" / "permissions_ca.key"));
}

TEST_F(KeystoreTest, EachRoleIsGrantedExactlyItsTopicsInTheDevicesPartitions) {
  const char* topics[] = {exo::dds::topic::joint_measurement, exo::dds::topic::state_estimate,
                          exo::dds::topic::torque_command,    exo::dds::topic::sample_log,
                          exo::dds::topic::process_status,    exo::dds::topic::estop};
  for (const sec::Role& role : sec::roles) {
    const std::string xml = read(root_ / "main" / std::string{role.name} / "permissions.xml");
    const std::string publish = block(xml, "publish");
    const std::string subscribe = block(xml, "subscribe");
    for (const char* topic : topics) {
      const auto listed = [topic](const auto& list) { return std::find(list.begin(), list.end(), topic) != list.end(); };
      const std::string entry = std::string{"<topic>"} + topic + "</topic>";
      EXPECT_EQ(publish.find(entry) != std::string::npos, listed(role.publishes)) << role.name << " publish " << topic;
      EXPECT_EQ(subscribe.find(entry) != std::string::npos, listed(role.subscribes)) << role.name << " read " << topic;
    }
    EXPECT_NE(xml.find("<partition>exo.*</partition>"), std::string::npos) << role.name;
    EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos) << role.name;
  }
  // Only the controller commands the plant.
  for (const sec::Role& role : sec::roles) {
    const std::string publish = block(read(root_ / "main" / std::string{role.name} / "permissions.xml"), "publish");
    EXPECT_EQ(publish.find(exo::dds::topic::torque_command) != std::string::npos, role.name == "controller");
  }
}

TEST_F(KeystoreTest, TheGovernanceEncryptsEverythingAndAdmitsNoUnauthenticatedParticipant) {
  const std::string xml = read(root_ / "main" / "governance.xml");
  EXPECT_NE(xml.find("<allow_unauthenticated_participants>false<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_join_access_control>true<"), std::string::npos);
  for (const char* kind : {"discovery_protection_kind", "liveliness_protection_kind", "metadata_protection_kind",
                           "data_protection_kind"}) {
    EXPECT_NE(xml.find(std::string{"<"} + kind + ">ENCRYPT<"), std::string::npos) << kind;
  }
  // Every submessage is encrypted already; whole-message encryption would risk Fast DDS 2.9's abort.
  EXPECT_NE(xml.find("<rtps_protection_kind>NONE<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_read_access_control>true<"), std::string::npos);
  EXPECT_NE(xml.find("<enable_write_access_control>true<"), std::string::npos);
}

TEST_F(KeystoreTest, AnExpiredCertificateIsRefusedNamingTheFileAndTheDate) {
  const fs::path keystore = spoilable();
  sec::renew_role(keystore, "controller",
                  {365, sec::parse_time("2020-01-01"), sec::parse_time("2020-01-02")});
  const std::string message = refusal(keystore, "controller");
  EXPECT_NE(message.find((keystore / "controller" / "cert.pem").string()), std::string::npos) << message;
  EXPECT_NE(message.find("expired on 2020-01-02 00:00:00 UTC"), std::string::npos) << message;
  EXPECT_EQ(refusal(keystore, "plant"), "");  // the other roles are untouched
  bool reported = false;
  for (const auto& line : sec::check_keystore(keystore)) {
    if (line.file == "controller/cert.pem") reported = line.problem.find("expired") != std::string::npos;
  }
  EXPECT_TRUE(reported);
}

TEST_F(KeystoreTest, ACertificateNotYetValidIsRefused) {
  const fs::path keystore = spoilable();
  const auto start = sec::Clock::now() + 48h;
  sec::renew_role(keystore, "observer", {365, start, start + 24h});
  EXPECT_NE(refusal(keystore, "observer").find("not valid before"), std::string::npos);
}

TEST_F(KeystoreTest, PermissionsReSignedByAnotherCaAreRefusedNamingTheFile) {
  const fs::path keystore = spoilable();
  const fs::path other = root_ / "other";
  auto ca = sec::pki::read_certificate(other / "permissions_ca.pem");
  auto ca_key = sec::pki::read_key(other / "private" / "permissions_ca.key");
  // The same document, more rights even: a forger's CA signs it.
  std::string xml = read(keystore / "plant" / "permissions.xml");
  xml.replace(xml.find("<topic>exo/joint_measurement</topic>"), 0, "<topic>exo/torque_command</topic>");
  sec::pki::write_signed(keystore / "plant" / "permissions.p7s", xml, ca.get(), ca_key.get());
  const std::string message = refusal(keystore, "plant");
  EXPECT_NE(message.find((keystore / "plant" / "permissions.p7s").string()), std::string::npos) << message;
  EXPECT_NE(message.find("does not verify against the permissions CA"), std::string::npos) << message;
}

TEST_F(KeystoreTest, AGovernanceSignedByAnotherCaIsRefused) {
  const fs::path keystore = spoilable();
  fs::copy_file(root_ / "other" / "governance.p7s", keystore / "governance.p7s", fs::copy_options::overwrite_existing);
  EXPECT_NE(refusal(keystore, "monitor").find("governance.p7s: its signature does not verify"), std::string::npos);
}

TEST_F(KeystoreTest, AnotherRolesIdentityIsRefusedAsTheWrongRole) {
  const fs::path keystore = spoilable();
  for (const char* file : {"cert.pem", "key.pem"}) {
    fs::copy_file(keystore / "monitor" / file, keystore / "controller" / file, fs::copy_options::overwrite_existing);
  }
  const std::string message = refusal(keystore, "controller");
  EXPECT_NE(message.find("is the certificate of 'exo-monitor', not of role controller"), std::string::npos) << message;
}

TEST_F(KeystoreTest, AnIdentityFromAnotherCaIsRefused) {
  const fs::path keystore = spoilable();
  for (const char* file : {"cert.pem", "key.pem"}) {
    fs::copy_file(root_ / "other" / "controller" / file, keystore / "controller" / file,
                  fs::copy_options::overwrite_existing);
  }
  EXPECT_NE(refusal(keystore, "controller").find("not issued by the identity CA"), std::string::npos);
}

TEST_F(KeystoreTest, AKeyOfAnotherCertificateIsRefused) {
  const fs::path keystore = spoilable();
  fs::copy_file(root_ / "other" / "plant" / "key.pem", keystore / "plant" / "key.pem", fs::copy_options::overwrite_existing);
  EXPECT_NE(refusal(keystore, "plant").find("does not match the certificate"), std::string::npos);
}

TEST_F(KeystoreTest, AMissingFileIsNamed) {
  const fs::path keystore = spoilable();
  fs::remove(keystore / "governance.p7s");
  EXPECT_EQ(refusal(keystore, "plant"), (keystore / "governance.p7s").string() + ": missing");
  EXPECT_NE(refusal(root_ / "nowhere", "plant").find("no such keystore folder"), std::string::npos);
}

TEST_F(KeystoreTest, AKeyReadableByOthersIsRefused) {
  const fs::path keystore = spoilable();
  ASSERT_EQ(::chmod((keystore / "plant" / "key.pem").c_str(), 0644), 0);
  EXPECT_NE(refusal(keystore, "plant").find("readable by others"), std::string::npos);
}

TEST_F(KeystoreTest, AnUnknownRoleIsABadArgument) {
  EXPECT_THROW((void)sec::participant_files(root_ / "main", "admin"), std::invalid_argument);
}

TEST_F(KeystoreTest, AKeystoreIsNeverOverwritten) {
  EXPECT_THROW(sec::create_keystore(root_ / "main", {}), sec::SecurityError);
  EXPECT_EQ(refusal(root_ / "main", "plant"), "");
}

TEST_F(KeystoreTest, RenewalRotatesTheKeyAndKeepsTheRoleUsable) {
  const fs::path keystore = spoilable();
  const std::string old_key = read(keystore / "operator" / "key.pem");
  sec::renew_role(keystore, "operator", {30, std::nullopt, std::nullopt});
  EXPECT_NE(read(keystore / "operator" / "key.pem"), old_key);
  EXPECT_EQ(refusal(keystore, "operator"), "");
  auto certificate = sec::pki::read_certificate(keystore / "operator" / "cert.pem");
  EXPECT_LT(sec::pki::not_after(certificate.get()), sec::Clock::now() + 31 * 24h);
}

TEST(KeystoreTime, ParsesDatesAndTimesAsUtc) {
  const auto date = sec::parse_time("2020-01-02");
  ASSERT_TRUE(date);
  EXPECT_EQ(sec::format_time(*date), "2020-01-02 00:00:00 UTC");
  EXPECT_EQ(sec::format_time(*sec::parse_time("2031-07-04T13:14:15")), "2031-07-04 13:14:15 UTC");
  EXPECT_FALSE(sec::parse_time("yesterday"));
  EXPECT_FALSE(sec::parse_time("2020-01-02 junk"));
}

}  // namespace

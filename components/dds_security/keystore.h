#pragma once
/// A deployment's DDS Security keystore (docs/security.md): its layout, making it, renewing a
/// role's identity, and checking what a participant of a role is about to load. Files and
/// OpenSSL only: no DDS. Every error names the file it is about.
///
/// Layout of a keystore folder:
///   identity_ca.pem  permissions_ca.pem   the two CAs' certificates (every host needs both)
///   governance.xml   governance.p7s       the domain's rules, and the same signed (S/MIME)
///   <role>/cert.pem  <role>/key.pem       the role's identity (key mode 0600)
///   <role>/permissions.xml  <role>/permissions.p7s   what the role may publish and read, signed
///   private/identity_ca.key  private/permissions_ca.key   the CA keys: stay on the keystore's
///                                                        machine, never copied to a host

#include <chrono>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace exo::security {

using Clock = std::chrono::system_clock;

/// A keystore file missing, unreadable, expired, signed by the wrong CA, or of another role.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a participant of one role loads (Fast DDS's dds.sec.* properties), as absolute paths.
struct ParticipantFiles {
  std::filesystem::path identity_ca;
  std::filesystem::path permissions_ca;
  std::filesystem::path governance;   ///< governance.p7s
  std::filesystem::path certificate;  ///< <role>/cert.pem
  std::filesystem::path private_key;  ///< <role>/key.pem
  std::filesystem::path permissions;  ///< <role>/permissions.p7s
};

/// The files of `role` in `keystore`, each checked as Fast DDS would and more (so a refusal names
/// the file, not "security initialization failed"): present and readable; both CAs and the
/// certificate valid at `now`; the certificate issued by the identity CA for this role
/// (CN=exo-<role>), its key matching it and readable by its owner only; both documents signed by
/// the permissions CA, the permissions granting this certificate's subject and valid at `now`.
/// Throws SecurityError (or for an unknown role std::invalid_argument).
[[nodiscard]] ParticipantFiles participant_files(const std::filesystem::path& keystore, std::string_view role,
                                                 Clock::time_point now = Clock::now());

struct KeystoreOptions {
  int ca_days = 3650;         ///< the CAs' lifetime
  int days = 365;             ///< each role's certificate and permissions
  std::string device = "*";   ///< the devices' partitions granted: exo.<device> (fnmatch pattern)
  int domain_min = 0;         ///< the domains governed and granted
  int domain_max = 232;
  std::string organization = "exo";  ///< O= of every subject
};

/// Makes a new keystore in `folder` (created; it must not exist or be empty): both CAs, the
/// governance and every role of roles.h. Throws SecurityError naming what failed.
void create_keystore(const std::filesystem::path& folder, const KeystoreOptions& options);

/// A role's new key and certificate (the old key is gone: a rotation), and its permissions
/// re-signed with the same validity. `not_before`/`not_after` override `days` (e.g. a planned
/// switch-over time).
struct RenewOptions {
  int days = 365;
  std::optional<Clock::time_point> not_before;
  std::optional<Clock::time_point> not_after;
};
void renew_role(const std::filesystem::path& keystore, std::string_view role, const RenewOptions& options);

/// What a host needs for `roles` (both CA certificates, the governance, each role's folder; no CA
/// key) copied into `out` (made; it must not exist or be empty), modes kept (keys 0600). Every
/// role's files are checked first (participant_files()). Throws SecurityError naming the file.
void export_roles(const std::filesystem::path& keystore, const std::vector<std::string>& roles,
                  const std::filesystem::path& out);

/// One line of `exo-security check`.
struct CheckedFile {
  std::string file;       ///< relative to the keystore
  std::string subject;    ///< whose it is ("CN=exo-plant,O=exo"; for a document, its signer)
  std::optional<Clock::time_point> not_after;
  std::string problem;    ///< "" if fine at `now`
};
/// Every certificate and signed document of the keystore, in layout order, each checked at `now`
/// (a role's files as participant_files() does). Missing roles are problems too.
[[nodiscard]] std::vector<CheckedFile> check_keystore(const std::filesystem::path& keystore,
                                                      Clock::time_point now = Clock::now());

/// "2027-12-17 20:41:07 UTC".
[[nodiscard]] std::string format_time(Clock::time_point time);
/// Parses "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM:SS" (UTC); nullopt if it is neither.
[[nodiscard]] std::optional<Clock::time_point> parse_time(std::string_view text);

}  // namespace exo::security

#include "dds_security/keystore.h"

#include <sys/stat.h>

#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <system_error>

#include "dds_security/pki.h"
#include "dds_security/roles.h"

namespace exo::security {

namespace fs = std::filesystem;

namespace {

// The layout (keystore.h); every path of it is spelled here only.
constexpr char identity_ca_file[] = "identity_ca.pem";
constexpr char permissions_ca_file[] = "permissions_ca.pem";
constexpr char governance_document[] = "governance.xml";
constexpr char governance_file[] = "governance.p7s";
constexpr char certificate_file[] = "cert.pem";
constexpr char key_file[] = "key.pem";
constexpr char permissions_document[] = "permissions.xml";
constexpr char permissions_file[] = "permissions.p7s";
constexpr char private_folder[] = "private";
constexpr char identity_ca_key[] = "identity_ca.key";
constexpr char permissions_ca_key[] = "permissions_ca.key";
constexpr char settings_file[] = "keystore.conf";

// Certificates start an hour back, so a host whose clock is a little behind accepts them at once.
constexpr auto backdate = std::chrono::hours{1};

std::string common_name_of(std::string_view role) { return "exo-" + std::string{role}; }

/// `time` in UTC, as strftime's `format` writes it.
std::string utc_text(Clock::time_point time, const char* format) {
  const std::time_t t = Clock::to_time_t(time);
  std::tm parts{};
  ::gmtime_r(&t, &parts);
  std::ostringstream text;
  text << std::put_time(&parts, format);
  return text.str();
}

/// The permissions documents' validity format (read back by parse_time()).
std::string xml_time(Clock::time_point time) { return utc_text(time, "%Y-%m-%dT%H:%M:%S"); }

std::string domains_xml(const KeystoreOptions& o, const char* indent) {
  return std::string{indent} + "<domains><id_range><min>" + std::to_string(o.domain_min) + "</min><max>" +
         std::to_string(o.domain_max) + "</max></id_range></domains>\n";
}

// Who joins (authenticated, permitted), discovery and liveliness encrypted; every topic's reads
// and writes checked against the permissions, its data and metadata (every submessage of its
// writers and readers) encrypted (docs/security.md, "What is protected"). Not the RTPS message as
// a whole: Fast DDS 2.9 does not leave room for what that encryption adds, and a message near its
// maximum size then trips an assertion that aborts the process (Debian builds keep assertions).
std::string governance_xml(const KeystoreOptions& o) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
      "  <domain_access_rules>\n"
      "    <domain_rule>\n";
  xml += domains_xml(o, "      ");
  xml +=
      "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      "      <enable_join_access_control>true</enable_join_access_control>\n"
      "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      "      <topic_access_rules>\n"
      "        <topic_rule>\n"
      "          <topic_expression>*</topic_expression>\n"
      "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
      "          <enable_read_access_control>true</enable_read_access_control>\n"
      "          <enable_write_access_control>true</enable_write_access_control>\n"
      "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
      "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
      "        </topic_rule>\n"
      "      </topic_access_rules>\n"
      "    </domain_rule>\n"
      "  </domain_access_rules>\n"
      "</dds>\n";
  return xml;
}

std::string criteria_xml(const char* kind, const std::array<std::string_view, 3>& topics, const KeystoreOptions& o) {
  std::string xml = std::string{"        <"} + kind + ">\n          <topics>\n";
  bool any = false;
  for (const auto topic : topics) {
    if (topic.empty()) continue;
    any = true;
    xml += "            <topic>" + std::string{topic} + "</topic>\n";
  }
  if (!any) return "";
  xml += "          </topics>\n          <partitions><partition>" + dds::device_partition(o.device) +
         "</partition></partitions>\n        </" + kind + ">\n";
  return xml;
}

std::string permissions_xml(const Role& role, const std::string& subject, Clock::time_point not_before,
                            Clock::time_point not_after, const KeystoreOptions& o) {
  std::string xml =
      "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" + common_name_of(role.name) + "\">\n"
      "      <subject_name>" + subject + "</subject_name>\n"
      // Fast DDS reads these as the host's local time: a day's margin at the start keeps a host
      // east of UTC from refusing a fresh keystore; the certificate's own end is exact.
      "      <validity><not_before>" + xml_time(not_before - std::chrono::hours{24}) + "</not_before><not_after>" +
      xml_time(not_after) + "</not_after></validity>\n"
      "      <allow_rule>\n";
  xml += domains_xml(o, "        ");
  xml += criteria_xml("publish", role.publishes, o);
  xml += criteria_xml("subscribe", role.subscribes, o);
  xml +=
      "      </allow_rule>\n"
      "      <default>DENY</default>\n"
      "    </grant>\n"
      "  </permissions>\n"
      "</dds>\n";
  return xml;
}

void make_folder(const fs::path& folder, mode_t mode) {
  std::error_code error;
  fs::create_directories(folder, error);
  if (error) throw SecurityError(folder.string() + ": cannot be created (" + error.message() + ")");
  if (::chmod(folder.c_str(), mode) != 0) throw SecurityError(folder.string() + ": chmod failed");
}

void write_settings(const fs::path& keystore, const KeystoreOptions& o) {
  std::ostringstream text;
  text << "# What exo-security renew re-grants; made by exo-security create.\n"
       << "device=" << o.device << "\ndomain_min=" << o.domain_min << "\ndomain_max=" << o.domain_max
       << "\norganization=" << o.organization << "\ndays=" << o.days << "\n";
  pki::write_text(keystore / settings_file, text.str());
}

KeystoreOptions read_settings(const fs::path& keystore) {
  const fs::path file = keystore / settings_file;
  std::ifstream in(file);
  if (!in) throw SecurityError(file.string() + ": missing (not a keystore made by exo-security create?)");
  KeystoreOptions o;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    const auto equals = line.find('=');
    const std::string key = line.substr(0, equals);
    const std::string value = equals == std::string::npos ? "" : line.substr(equals + 1);
    try {
      if (key == "device") o.device = value;
      else if (key == "domain_min") o.domain_min = std::stoi(value);
      else if (key == "domain_max") o.domain_max = std::stoi(value);
      else if (key == "organization") o.organization = value;
      else if (key == "days") o.days = std::stoi(value);
      else throw std::invalid_argument("unknown key");
    } catch (const std::exception&) {
      throw SecurityError(file.string() + ":" + std::to_string(number) + ": cannot read '" + line + "'");
    }
  }
  return o;
}

struct Authority {
  pki::Certificate certificate;
  pki::Key key;
};

Authority read_authority(const fs::path& keystore, const char* certificate, const char* key) {
  return {pki::read_certificate(keystore / certificate), pki::read_key(keystore / private_folder / key)};
}

/// A role's key, certificate and signed permissions, written into <keystore>/<role>/.
void issue_role(const fs::path& keystore, const Role& role, const KeystoreOptions& o, Clock::time_point not_before,
                Clock::time_point not_after, const Authority& identity_ca, const Authority& permissions_ca) {
  const fs::path folder = keystore / std::string{role.name};
  make_folder(folder, 0700);
  pki::Key key = pki::make_key();
  pki::Certificate certificate = pki::make_certificate({common_name_of(role.name), o.organization, not_before,
                                                        not_after, false},
                                                       key.get(), identity_ca.certificate.get(),
                                                       identity_ca.key.get());
  const std::string document = permissions_xml(role, pki::subject(certificate.get()), not_before, not_after, o);
  // A failure part way leaves a key that does not match its certificate: the check names it.
  pki::write_key(folder / key_file, key.get());
  pki::write_certificate(folder / certificate_file, certificate.get());
  pki::write_text(folder / permissions_document, document);
  pki::write_signed(folder / permissions_file, document, permissions_ca.certificate.get(), permissions_ca.key.get());
}

Clock::time_point now_in_seconds() {
  return std::chrono::time_point_cast<std::chrono::seconds>(Clock::now());
}

/// The problem with a certificate's dates at `now`, or "".
std::string dates_problem(X509* certificate, Clock::time_point now) {
  if (now < pki::not_before(certificate)) return "not valid before " + format_time(pki::not_before(certificate));
  if (now > pki::not_after(certificate)) return "expired on " + format_time(pki::not_after(certificate));
  return "";
}

std::string element_text(const std::string& xml, const std::string& tag) {
  const std::string open = "<" + tag + ">";
  const auto start = xml.find(open);
  if (start == std::string::npos) return "";
  const auto end = xml.find("</" + tag + ">", start);
  if (end == std::string::npos) return "";
  std::string text = xml.substr(start + open.size(), end - start - open.size());
  const auto first = text.find_first_not_of(" \t\r\n");
  const auto last = text.find_last_not_of(" \t\r\n");
  return first == std::string::npos ? "" : text.substr(first, last - first + 1);
}

/// Why the permissions `document` (from `file`) do not serve `subject` at `now`, or "".
std::string permissions_problem(const std::string& document, const std::string& subject, Clock::time_point now) {
  if (element_text(document, "subject_name") != subject) {
    return "grants '" + element_text(document, "subject_name") + "', not the certificate's subject '" + subject + "'";
  }
  const auto not_before = parse_time(element_text(document, "not_before"));
  const auto not_after = parse_time(element_text(document, "not_after"));
  if (!not_before || !not_after) return "has no readable <validity>";
  if (now < *not_before) return "not valid before " + format_time(*not_before);
  if (now > *not_after) return "expired on " + format_time(*not_after);
  return "";
}

}  // namespace

std::string format_time(Clock::time_point time) { return utc_text(time, "%Y-%m-%d %H:%M:%S UTC"); }

std::optional<Clock::time_point> parse_time(std::string_view text) {
  std::tm parts{};
  const std::string copy{text};
  const char* end = ::strptime(copy.c_str(), "%Y-%m-%dT%H:%M:%S", &parts);
  if (end == nullptr || *end != '\0') {
    parts = {};
    end = ::strptime(copy.c_str(), "%Y-%m-%d", &parts);
    if (end == nullptr || *end != '\0') return std::nullopt;
  }
  return Clock::from_time_t(::timegm(&parts));
}

ParticipantFiles participant_files(const fs::path& keystore_in, std::string_view role_name, Clock::time_point now) {
  const Role* role = find_role(role_name);
  if (role == nullptr) {
    throw std::invalid_argument("security role '" + std::string{role_name} + "' is not one of " + role_names);
  }
  std::error_code error;
  const fs::path keystore = fs::absolute(keystore_in, error);
  if (!fs::is_directory(keystore, error)) {
    throw SecurityError(keystore_in.string() + ": no such keystore folder (make one with exo-security create)");
  }
  const fs::path folder = keystore / std::string{role->name};
  ParticipantFiles files{keystore / identity_ca_file, keystore / permissions_ca_file, keystore / governance_file,
                         folder / certificate_file,   folder / key_file,               folder / permissions_file};

  const pki::Certificate identity_ca = pki::read_certificate(files.identity_ca);
  if (const auto problem = dates_problem(identity_ca.get(), now); !problem.empty()) {
    throw SecurityError(files.identity_ca.string() + ": the identity CA " + problem);
  }
  const pki::Certificate permissions_ca = pki::read_certificate(files.permissions_ca);
  if (const auto problem = dates_problem(permissions_ca.get(), now); !problem.empty()) {
    throw SecurityError(files.permissions_ca.string() + ": the permissions CA " + problem);
  }
  const pki::Certificate certificate = pki::read_certificate(files.certificate);
  if (const auto problem = pki::issued_by(certificate.get(), identity_ca.get()); !problem.empty()) {
    throw SecurityError(files.certificate.string() + ": not issued by the identity CA " + files.identity_ca.string() +
                        " (" + problem + ")");
  }
  if (pki::common_name(certificate.get()) != common_name_of(role->name)) {
    throw SecurityError(files.certificate.string() + ": is the certificate of '" + pki::common_name(certificate.get()) +
                        "', not of role " + std::string{role->name} + " (CN=" + common_name_of(role->name) + ")");
  }
  if (const auto problem = dates_problem(certificate.get(), now); !problem.empty()) {
    throw SecurityError(files.certificate.string() + ": the certificate " + problem +
                        " (renew it: exo-security renew " + keystore_in.string() + " " + std::string{role->name} + ")");
  }
  struct stat status {};
  if (::stat(files.private_key.c_str(), &status) == 0 && (status.st_mode & 0077) != 0) {
    throw SecurityError(files.private_key.string() + ": the private key is readable by others (chmod 600 it)");
  }
  const pki::Key key = pki::read_key(files.private_key);
  if (!pki::key_matches(certificate.get(), key.get())) {
    throw SecurityError(files.private_key.string() + ": does not match the certificate " + files.certificate.string());
  }
  (void)pki::read_signed(files.governance, permissions_ca.get());
  const std::string permissions = pki::read_signed(files.permissions, permissions_ca.get());
  if (const auto problem = permissions_problem(permissions, pki::subject(certificate.get()), now); !problem.empty()) {
    throw SecurityError(files.permissions.string() + ": " + problem);
  }
  return files;
}

void create_keystore(const fs::path& folder, const KeystoreOptions& o) {
  std::error_code error;
  if (fs::exists(folder, error) && !(fs::is_directory(folder, error) && fs::is_empty(folder, error))) {
    throw SecurityError(folder.string() + ": exists and is not empty (a keystore is never overwritten)");
  }
  if (o.days <= 0 || o.ca_days < o.days) {
    throw std::invalid_argument("--days must be positive and no more than --ca-days");
  }
  if (o.domain_min < 0 || o.domain_max > 232 || o.domain_min > o.domain_max) {
    throw std::invalid_argument("domains must be a range within 0..232");
  }
  make_folder(folder, 0755);
  make_folder(folder / private_folder, 0700);
  const Clock::time_point start = now_in_seconds() - backdate;
  const Clock::time_point ca_end = start + std::chrono::hours{24} * o.ca_days;
  auto make_authority = [&](const char* name) {
    Authority ca{nullptr, pki::make_key()};
    ca.certificate = pki::make_certificate({name, o.organization, start, ca_end, true}, ca.key.get(), nullptr,
                                           ca.key.get());
    return ca;
  };
  const Authority identity_ca = make_authority("exo identity CA");
  const Authority permissions_ca = make_authority("exo permissions CA");
  pki::write_key(folder / private_folder / identity_ca_key, identity_ca.key.get());
  pki::write_key(folder / private_folder / permissions_ca_key, permissions_ca.key.get());
  pki::write_certificate(folder / identity_ca_file, identity_ca.certificate.get());
  pki::write_certificate(folder / permissions_ca_file, permissions_ca.certificate.get());
  write_settings(folder, o);
  const std::string governance = governance_xml(o);
  pki::write_text(folder / governance_document, governance);
  pki::write_signed(folder / governance_file, governance, permissions_ca.certificate.get(), permissions_ca.key.get());
  for (const Role& role : roles) {
    issue_role(folder, role, o, start, start + std::chrono::hours{24} * o.days, identity_ca, permissions_ca);
  }
}

void renew_role(const fs::path& keystore, std::string_view role_name, const RenewOptions& r) {
  const Role* role = find_role(role_name);
  if (role == nullptr) {
    throw std::invalid_argument("role '" + std::string{role_name} + "' is not one of " + role_names);
  }
  const KeystoreOptions o = read_settings(keystore);
  const Authority identity_ca = read_authority(keystore, identity_ca_file, identity_ca_key);
  const Authority permissions_ca = read_authority(keystore, permissions_ca_file, permissions_ca_key);
  const Clock::time_point not_before = r.not_before.value_or(now_in_seconds() - backdate);
  const Clock::time_point not_after = r.not_after.value_or(not_before + backdate + std::chrono::hours{24} * r.days);
  if (not_after <= not_before) throw std::invalid_argument("the certificate would end before it starts");
  if (not_after > pki::not_after(identity_ca.certificate.get())) {
    throw SecurityError((keystore / identity_ca_file).string() + ": the identity CA ends on " +
                        format_time(pki::not_after(identity_ca.certificate.get())) +
                        ", before the certificate would: make a new keystore");
  }
  issue_role(keystore, *role, o, not_before, not_after, identity_ca, permissions_ca);
}

void export_roles(const fs::path& keystore, const std::vector<std::string>& role_list, const fs::path& out) {
  std::error_code error;
  if (fs::exists(out, error) && !(fs::is_directory(out, error) && fs::is_empty(out, error))) {
    throw SecurityError(out.string() + ": exists and is not empty");
  }
  for (const auto& role : role_list) (void)participant_files(keystore, role);  // refuses a bad role or file
  make_folder(out, 0755);
  const auto copy = [&](const fs::path& relative) {
    fs::copy_file(keystore / relative, out / relative, fs::copy_options::overwrite_existing, error);
    if (error) throw SecurityError((out / relative).string() + ": cannot be written (" + error.message() + ")");
  };
  for (const char* shared : {identity_ca_file, permissions_ca_file, governance_document, governance_file}) copy(shared);
  for (const auto& role : role_list) {
    make_folder(out / role, 0700);
    for (const char* file : {certificate_file, key_file, permissions_document, permissions_file}) {
      copy(fs::path{role} / file);
    }
  }
}

std::vector<CheckedFile> check_keystore(const fs::path& keystore, Clock::time_point now) {
  std::vector<CheckedFile> lines;
  auto certificate_line = [&](const fs::path& relative) -> pki::Certificate {
    CheckedFile line{relative.string(), "", std::nullopt, ""};
    pki::Certificate certificate;
    try {
      certificate = pki::read_certificate(keystore / relative);
      line.subject = pki::subject(certificate.get());
      line.not_after = pki::not_after(certificate.get());
      line.problem = dates_problem(certificate.get(), now);
    } catch (const SecurityError& e) {
      line.problem = e.what();
    }
    lines.push_back(std::move(line));
    return certificate;
  };
  const pki::Certificate identity_ca = certificate_line(identity_ca_file);
  const pki::Certificate permissions_ca = certificate_line(permissions_ca_file);
  {
    CheckedFile line{governance_file, "", std::nullopt, ""};
    try {
      if (permissions_ca) {
        (void)pki::read_signed(keystore / governance_file, permissions_ca.get());
        line.subject = "signed by " + pki::subject(permissions_ca.get());
      } else {
        line.problem = "cannot be checked without the permissions CA";
      }
    } catch (const SecurityError& e) {
      line.problem = e.what();
    }
    lines.push_back(std::move(line));
  }
  for (const Role& role : roles) {
    const fs::path folder{std::string{role.name}};
    pki::Certificate certificate = certificate_line(folder / certificate_file);
    CheckedFile permissions{(folder / permissions_file).string(), "", std::nullopt, ""};
    try {
      (void)participant_files(keystore, role.name, now);
      if (certificate) {
        permissions.subject = "grants " + pki::subject(certificate.get());
        permissions.not_after = pki::not_after(certificate.get());
      }
    } catch (const SecurityError& e) {
      // A role's file problem goes on the line of the file it names.
      const std::string what = e.what();
      CheckedFile* target = &permissions;
      if (what.find(certificate_file) != std::string::npos || what.find(key_file) != std::string::npos) {
        target = &lines.back();
      }
      if (target->problem.empty()) target->problem = what;
    }
    lines.push_back(std::move(permissions));
  }
  return lines;
}

}  // namespace exo::security

#pragma once
/// Who may do what on the domain once security is on (docs/security.md, "Roles"): the one list
/// the permissions documents are written from and the tests check against. No OpenSSL, no DDS.

#include <array>
#include <optional>
#include <string_view>

#include "dds_transport/topics.h"

namespace exo::security {

struct Role {
  std::string_view name;      ///< the keystore folder and the certificate's CN ("exo-<name>")
  std::string_view programs;  ///< who runs with it, for `exo-security check` and the docs
  std::array<std::string_view, 3> publishes;   ///< topic names; "" ends the list
  std::array<std::string_view, 3> subscribes;  ///< topic names; "" ends the list
};

// Least privilege: the control path has one writer role per topic (plant: measurements and the
// sample log, observer: estimates, controller: commands); the monitor reads the log only. Every
// process publishes its status, which the others need to start and to end together.
inline constexpr std::array<Role, 6> roles{{
    {"plant", "exo-plant",
     {dds::topic::joint_measurement, dds::topic::sample_log, dds::topic::process_status},
     {dds::topic::torque_command, dds::topic::estop, dds::topic::process_status}},
    {"observer", "exo-observer",
     {dds::topic::state_estimate, dds::topic::process_status, ""},
     {dds::topic::joint_measurement, dds::topic::process_status, ""}},
    {"controller", "exo-controller",
     {dds::topic::torque_command, dds::topic::process_status, ""},
     {dds::topic::state_estimate, dds::topic::process_status, ""}},
    {"monitor", "exo-monitor",
     {dds::topic::process_status, "", ""},
     {dds::topic::sample_log, dds::topic::process_status, ""}},
    {"operator", "exo-estop",
     {dds::topic::estop, "", ""},
     {dds::topic::process_status, "", ""}},
    // exo-doctor and exo-launch's pre-flight: a participant that only looks.
    {"doctor", "exo-doctor, exo-launch",
     {"", "", ""},
     {dds::topic::process_status, "", ""}},
}};

[[nodiscard]] constexpr const Role* find_role(std::string_view name) noexcept {
  for (const Role& role : roles) {
    if (role.name == name) return &role;
  }
  return nullptr;
}

/// "plant, observer, controller, monitor, operator, doctor", for messages.
inline constexpr char role_names[] = "plant, observer, controller, monitor, operator, doctor";

}  // namespace exo::security

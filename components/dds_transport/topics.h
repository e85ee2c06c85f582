#pragma once
/// Every DDS topic name and QoS profile name of exo, in one place (issue 3). No Fast DDS here:
/// any process, test or script may include it.

#include <cstdint>
#include <string_view>

namespace exo::dds {

/// All topics live under this prefix, so a capture or a discovery tool can filter exo's traffic.
inline constexpr std::string_view topic_prefix = "exo/";

namespace topic {
inline constexpr char joint_measurement[] = "exo/joint_measurement";  ///< plant -> observer, controller
inline constexpr char state_estimate[] = "exo/state_estimate";        ///< observer -> controller
inline constexpr char torque_command[] = "exo/torque_command";        ///< controller -> plant
inline constexpr char plant_truth[] = "exo/plant_truth";              ///< plant -> monitor
inline constexpr char reference[] = "exo/reference";                  ///< controller -> monitor
inline constexpr char process_status[] = "exo/process_status";        ///< every process -> monitor, launcher
// The monitor's copies of the control path's samples, written after the control write on a
// stream with the monitor's QoS (reliable in lockstep, best effort in real time), so the control
// topics carry only the control path's readers.
inline constexpr char monitor_state_estimate[] = "exo/monitor/state_estimate";  ///< observer -> monitor
inline constexpr char monitor_torque_command[] = "exo/monitor/torque_command";  ///< controller -> monitor
}  // namespace topic

static_assert(std::string_view{topic::joint_measurement}.starts_with(topic_prefix));
static_assert(std::string_view{topic::state_estimate}.starts_with(topic_prefix));
static_assert(std::string_view{topic::torque_command}.starts_with(topic_prefix));
static_assert(std::string_view{topic::plant_truth}.starts_with(topic_prefix));
static_assert(std::string_view{topic::reference}.starts_with(topic_prefix));
static_assert(std::string_view{topic::process_status}.starts_with(topic_prefix));
static_assert(std::string_view{topic::monitor_state_estimate}.starts_with(topic_prefix));
static_assert(std::string_view{topic::monitor_torque_command}.starts_with(topic_prefix));

/// Profile names in idl/qos_profiles.xml (docs/dds.md explains each).
namespace profile {
inline constexpr char participant[] = "exo_participant";
// realtime control path (measurement, estimate, command): best effort, KEEP_LAST 1, data-sharing
inline constexpr char control_writer[] = "control_writer";
inline constexpr char control_reader[] = "control_reader";
// lockstep control path: reliable KEEP_ALL, nothing lost
inline constexpr char lockstep_writer[] = "lockstep_writer";
inline constexpr char lockstep_reader[] = "lockstep_reader";
// monitor streams in realtime: never make a control-path writer wait
inline constexpr char monitor_stream_writer[] = "monitor_stream_writer";  ///< PlantTruth, Reference
inline constexpr char monitor_reader[] = "monitor_reader";                ///< every monitor subscription
// monitor streams in lockstep: reliable, nothing lost
inline constexpr char lockstep_monitor_writer[] = "lockstep_monitor_writer";
inline constexpr char lockstep_monitor_reader[] = "lockstep_monitor_reader";
// heartbeats
inline constexpr char status_writer[] = "status_writer";
inline constexpr char status_reader[] = "status_reader";
// Fast DDS defaults (the floor benchmark's "untuned" comparison)
inline constexpr char untuned_writer[] = "untuned_writer";
inline constexpr char untuned_reader[] = "untuned_reader";
}  // namespace profile

/// JointMeasurement.applied_command_seq when no command has been applied yet.
inline constexpr std::uint64_t no_sequence = ~std::uint64_t{0};

/// Environment variables read by DdsParticipant (an explicit option wins over both).
inline constexpr char domain_id_env[] = "EXO_DOMAIN_ID";
inline constexpr char qos_file_env[] = "EXO_QOS_FILE";

}  // namespace exo::dds

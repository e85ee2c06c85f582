#pragma once
/// Every DDS topic name and QoS profile name of exo, in one place. No Fast DDS here:
/// any process, test or script may include it.

#include <cstdint>
#include <string>
#include <string_view>

namespace exo::dds {

/// All topics live under this prefix, so a capture or a discovery tool can filter exo's traffic.
inline constexpr std::string_view topic_prefix = "exo/";

namespace topic {
// The loop: one writer and one reader per hop (docs/dds.md, "One writer per hop").
inline constexpr char joint_measurement[] = "exo/joint_measurement";  ///< plant -> observer
inline constexpr char state_estimate[] = "exo/state_estimate";        ///< observer -> controller (carries y_k)
inline constexpr char torque_command[] = "exo/torque_command";        ///< controller -> plant (carries the estimate)
// Off the loop.
inline constexpr char sample_log[] = "exo/sample_log";                ///< plant -> monitor, SampleLogBatch
inline constexpr char process_status[] = "exo/process_status";        ///< every process -> monitor, launcher
inline constexpr char estop[] = "exo/estop";                          ///< operator (exo-estop) -> plant, EStopRequest
}  // namespace topic

static_assert(std::string_view{topic::joint_measurement}.starts_with(topic_prefix));
static_assert(std::string_view{topic::state_estimate}.starts_with(topic_prefix));
static_assert(std::string_view{topic::torque_command}.starts_with(topic_prefix));
static_assert(std::string_view{topic::sample_log}.starts_with(topic_prefix));
static_assert(std::string_view{topic::process_status}.starts_with(topic_prefix));
static_assert(std::string_view{topic::estop}.starts_with(topic_prefix));

/// Every publisher and subscriber of a participant is in the one partition of its device,
/// "exo.<device>", so devices sharing a domain never match (docs/dds.md, "Devices"); topic names
/// and types stay the same for every device.
inline constexpr std::string_view device_partition_prefix = "exo.";
/// The device of a participant made without one (tools and tests): a scenario's default too.
inline constexpr char default_device[] = "exo";
[[nodiscard]] inline std::string device_partition(std::string_view device) {
  return std::string{device_partition_prefix} + std::string{device};
}
/// The participant property that announces the device to discovery tools (exo-doctor).
inline constexpr char device_property[] = "exo.device";

/// Profile names in idl/qos_profiles.xml (docs/dds.md explains each).
namespace profile {
inline constexpr char participant[] = "exo_participant";
// realtime control path (measurement, estimate, command): best effort, KEEP_LAST 1, data-sharing
inline constexpr char control_writer[] = "control_writer";
inline constexpr char control_reader[] = "control_reader";                    ///< controller: newest only
inline constexpr char control_reader_in_order[] = "control_reader_in_order";  ///< observer: every sample of a burst
inline constexpr char command_reader[] = "command_reader";  ///< plant: every command in order, no data-sharing
// reliable KEEP_ALL control path: not used by the processes (the floor's --qos lockstep, tests)
inline constexpr char lockstep_writer[] = "lockstep_writer";
inline constexpr char lockstep_reader[] = "lockstep_reader";
// the plant's sample log to the monitor: best effort in real time (a stopped monitor loses
// batches, never delays anything), reliable in lockstep (nothing lost; a slow monitor slows the run)
inline constexpr char sample_log_writer[] = "sample_log_writer";
inline constexpr char sample_log_reader[] = "sample_log_reader";
inline constexpr char lockstep_sample_log_writer[] = "lockstep_sample_log_writer";
inline constexpr char lockstep_sample_log_reader[] = "lockstep_sample_log_reader";
// heartbeats
inline constexpr char status_writer[] = "status_writer";
inline constexpr char status_reader[] = "status_reader";
// the e-stop: reliable, transient-local, KEEP_LAST 1 (a late plant still sees the newest request)
inline constexpr char estop_writer[] = "estop_writer";
inline constexpr char estop_reader[] = "estop_reader";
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

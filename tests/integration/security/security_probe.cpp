// security_probe: what a participant of the test's choosing can do on a domain, for
// security_test.sh. With no --security it is a rogue with no certificate; with --security DIR
// --role R it holds R's identity and permissions.
//   --try read-control      readers on the control topics and the sample log
//   --try publish-commands  a torque command writer: NaN, ±100 N·m and in-range but wrong
//                           (hip +3, knee −3 N·m) commands, three every millisecond, seqs counting
//                           up from 0 (it cannot read the plant's)
// for --seconds; both may be given (one participant). --no-command-reader leaves out the reader of
// exo/torque_command: without security the controller would count it as a plant-side reader of its
// commands, and a silent one makes it refuse to start (as it should). Prints one line per endpoint: refused (the
// creation error), or what it sent or received and the most peers of other participants it ever
// matched (its own reader and writer of exo/torque_command match each other, and its samples reach
// its own reader: neither is counted). Exit 0, 7 if an endpoint was refused, 2 for bad options.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/log/Log.hpp>

#include "dds_transport/exo_types.h"
#include "dds_transport/participant.h"
#include "process_support/exit_codes.h"

namespace {

using Clock = std::chrono::steady_clock;

template <class T>
struct Counted {
  std::unique_ptr<exo::dds::Reader<T>> reader;
  std::atomic<std::uint64_t> samples{0};  ///< from other participants
  int most_matched = 0;                   ///< writers of other participants
};

/// The writer and readers of one participant; `own` identifies its endpoints.
struct Probe {
  explicit Probe(exo::dds::DdsParticipant& p) : participant(p) {}
  exo::dds::DdsParticipant& participant;
  exo::SampleSource own;
  bool refused = false;
  bool writes_commands = false;  ///< its own command writer exists (and matches its command reader)
  Counted<exo_msgs::JointMeasurement> measurements;
  Counted<exo_msgs::StateEstimate> estimates;
  Counted<exo_msgs::TorqueCommand> commands;
  Counted<exo_msgs::SampleLogBatch> logs;
};

void track(Probe& probe);

void publish_commands(Probe& probe, double seconds) {
  std::optional<exo::dds::Writer<exo_msgs::TorqueCommand>> commands;
  try {
    commands.emplace(probe.participant, exo::dds::profile::control_writer);
  } catch (const exo::dds::DdsSetupError& e) {
    std::cout << "security_probe: " << exo::dds::topic::torque_command << " writer refused: " << e.what() << "\n";
    probe.refused = true;
    return;
  }
  probe.writes_commands = true;
  const int own_readers = probe.commands.reader ? 1 : 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::uint64_t seq = 0, written = 0, failed = 0;
  int most_matched = 0;
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  auto next = Clock::now();
  while (Clock::now() < until) {
    for (const auto& torque : {std::array<double, 2>{nan, nan}, std::array<double, 2>{100.0, -100.0},
                               std::array<double, 2>{3.0, -3.0}}) {
      exo_msgs::TorqueCommand command;
      command.seq(seq);
      command.torque_Nm(torque);
      (commands->write(command) ? written : failed) += 1;
    }
    ++seq;
    most_matched = std::max(most_matched, commands->matched_count() - own_readers);
    track(probe);
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  std::cout << fmt::format("security_probe: {} writer: {} commands written (NaN, ±100 N·m, 3 N·m; seqs 0..{}), "
                           "{} failed, at most {} reader(s) matched\n",
                           exo::dds::topic::torque_command, written, seq, failed, most_matched);
}

template <class T>
void open_reader(Probe& probe, Counted<T>& counted) {
  try {
    counted.reader = std::make_unique<exo::dds::Reader<T>>(
        probe.participant, exo::dds::profile::control_reader_in_order,
        typename exo::dds::Reader<T>::SourcedCallback{[&counted, &probe](const T&, const exo::SampleSource& source) {
          if (!source.same_participant(probe.own)) counted.samples.fetch_add(1);
        }});
  } catch (const exo::dds::DdsSetupError& e) {
    std::cout << "security_probe: " << exo::dds::TopicTraits<T>::topic_name << " reader refused: " << e.what() << "\n";
    probe.refused = true;
  }
}

/// Its own writer of commands (if it has one) matches its command reader: not counted.
template <class T>
void track(Counted<T>& counted, int own_writers) {
  if (counted.reader) counted.most_matched = std::max(counted.most_matched, counted.reader->matched_count() - own_writers);
}

template <class T>
void report_reader(const Counted<T>& counted) {
  if (!counted.reader) return;
  std::cout << fmt::format("security_probe: {} reader: {} samples, at most {} writer(s) matched\n",
                           exo::dds::TopicTraits<T>::topic_name, counted.samples.load(), counted.most_matched);
}

void track(Probe& probe) {
  track(probe.measurements, 0);
  track(probe.estimates, 0);
  track(probe.commands, probe.writes_commands ? 1 : 0);
  track(probe.logs, 0);
}

void open_readers(Probe& probe, bool command_reader) {
  open_reader(probe, probe.measurements);
  open_reader(probe, probe.estimates);
  if (command_reader) open_reader(probe, probe.commands);
  open_reader(probe, probe.logs);
}

void report_readers(const Probe& probe) {
  report_reader(probe.measurements);
  report_reader(probe.estimates);
  report_reader(probe.commands);
  report_reader(probe.logs);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"security_probe: a rogue or a permitted participant's attempts on a domain (tests only)"};
  int domain = 0;
  double seconds = 2.0;
  std::vector<std::string> actions;
  std::optional<std::string> security_dir;
  std::string role;
  exo::dds::TransportKind transport = exo::dds::TransportKind::automatic;
  app.add_option("--domain", domain)->required()->check(CLI::Range(0, 232));
  app.add_option("--seconds", seconds)->check(CLI::PositiveNumber);
  app.add_option("--try", actions)->required()->check(CLI::IsMember({"publish-commands", "read-control"}));
  app.add_option("--security", security_dir, "keystore: join with --role's identity");
  app.add_option("--role", role, "the keystore role to join as");
  bool no_command_reader = false;
  app.add_flag("--no-command-reader", no_command_reader, "read-control: no reader of exo/torque_command");
  app.add_flag_function("--udp", [&transport](std::int64_t) { transport = exo::dds::TransportKind::udp; });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? exo::exit_codes::finished : exo::exit_codes::bad_input;
  }
  // Fast DDS logs a refused endpoint on stdout from its own thread, which can split the probe's
  // lines there; the probe reports each refusal itself.
  eprosima::fastdds::dds::Log::ClearConsumers();
  try {
    auto options = exo::dds::ParticipantOptions::named("intruder", domain);
    options.security_dir = security_dir;
    options.security_role = role;
    options.transport = transport;
    exo::dds::DdsParticipant participant(options);
    std::cout << "security_probe: joined " << participant.where() << "\n" << std::flush;
    Probe probe{participant};
    const auto& prefix = participant.native()->guid().guidPrefix;
    std::copy_n(prefix.value, exo::SampleSource::prefix_size, probe.own.writer_guid.begin());
    const auto wants = [&actions](const char* action) {
      return std::find(actions.begin(), actions.end(), action) != actions.end();
    };
    if (wants("read-control")) open_readers(probe, !no_command_reader);
    if (wants("publish-commands")) {
      publish_commands(probe, seconds);
    } else {
      const auto until = Clock::now() + std::chrono::duration<double>(seconds);
      while (Clock::now() < until) {
        track(probe);
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    if (wants("read-control")) report_readers(probe);
    return probe.refused ? exo::exit_codes::io_error : exo::exit_codes::finished;
  } catch (const std::invalid_argument& e) {
    std::cout << "security_probe: error: " << e.what() << "\n";
    return exo::exit_codes::bad_input;
  } catch (const std::exception& e) {
    std::cout << "security_probe: error: " << e.what() << "\n";
    return exo::exit_codes::io_error;
  }
}

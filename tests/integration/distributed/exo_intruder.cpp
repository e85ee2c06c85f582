// exo-intruder: a participant built from the project's IDL that joins a running system's domain
// and lies to it, for spoof_test.sh: statuses "plant FINISHED" and "plant FAILED" from its own
// participant, and measurements, estimates and sample-log batches with far-future seqs from its
// own writers, for a given time. The observer, the controller and the monitor must ignore all of
// it and count it. With --silent it only holds a sample-log writer and says nothing (no status,
// no sample), for lone_process_test.sh: a monitor that matches it must not start on that alone.
//
//   exo-intruder --domain D --seconds S [--silent]
#include <chrono>
#include <cstring>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>

#include "dds_transport/exo_types.h"
#include "dds_transport/topics.h"

int main(int argc, char** argv) {
  CLI::App app{"exo-intruder: spoofed plant statuses and far-future samples on a domain (tests only)"};
  int domain = 0;
  double seconds = 2.0;
  app.add_option("--domain", domain, "DDS domain id")->required();
  bool silent = false;
  app.add_option("--seconds", seconds, "how long to keep sending")->check(CLI::PositiveNumber);
  app.add_flag("--silent", silent, "only a sample-log writer, matched and silent: no status, no sample");
  CLI11_PARSE(app, argc, argv);
  if (silent) {
    exo::dds::DdsParticipant participant(exo::dds::ParticipantOptions::named("intruder", domain));
    exo::dds::Writer<exo_msgs::SampleLogBatch> logs(participant, exo::dds::profile::sample_log_writer);
    std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
    std::cout << "exo-intruder: silent for " << seconds << " s, " << logs.matched_count() << " reader(s) matched\n";
    return 0;
  }

  exo::dds::DdsParticipant participant(exo::dds::ParticipantOptions::named("intruder", domain));
  exo::dds::Writer<exo_msgs::ProcessStatus> statuses(participant, exo::dds::profile::status_writer);
  exo::dds::Writer<exo_msgs::JointMeasurement> measurements(participant, exo::dds::profile::control_writer);
  exo::dds::Writer<exo_msgs::StateEstimate> estimates(participant, exo::dds::profile::control_writer);
  exo::dds::Writer<exo_msgs::SampleLogBatch> logs(participant, exo::dds::profile::sample_log_writer);

  exo_msgs::ProcessStatus status;
  std::array<char, 32> name{};
  std::memcpy(name.data(), "plant", 5);
  status.process_name(name);
  std::uint64_t sent = 0;
  std::uint64_t refused = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (std::uint64_t i = 0; std::chrono::steady_clock::now() < until; ++i) {
    status.state(i % 2 == 0 ? exo_msgs::PROCESS_FINISHED : exo_msgs::PROCESS_FAILED);
    exo_msgs::JointMeasurement m;
    m.seq(1'000'000'000ULL + i);
    exo_msgs::StateEstimate e;
    e.seq(1'000'000'000ULL + i);
    exo_msgs::SampleLogBatch batch;
    batch.batch_index(1'000'000'000ULL + i);
    exo_msgs::SampleLog record;
    exo_msgs::PlantTruth truth;
    truth.seq(1'000'000'000ULL + i);
    record.truth(truth);
    record.command_received(true);
    batch.samples().push_back(record);
    for (const bool ok : {statuses.write(status), measurements.write(m), estimates.write(e), logs.write(batch)}) {
      ok ? ++sent : ++refused;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::cout << "exo-intruder: sent " << sent << " samples, refused " << refused << "\n";
  return refused == 0 ? 0 : 1;
}

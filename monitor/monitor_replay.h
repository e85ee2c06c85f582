#pragma once
/// exo-monitor --replay run.mcap: the monitor again, offline. It reads a recording (run_recorder.h),
/// builds the same MonitorCore from the scenario and settings recorded first, feeds it the batches
/// in the order the live monitor logged them, with the clock offsets it used at those points and
/// the peers' statuses its summary was built from, ends the run as the recording says it ended,
/// and writes the run folder: the same series.csv and summary.json as the live run.

#include <filesystem>
#include <ostream>

namespace exo {

struct ReplayOptions {
  std::filesystem::path recording;  ///< run.mcap
  std::filesystem::path output;     ///< the run folder to write; empty: replay/ beside the recording
};

/// Replays and writes the folder; returns the process's exit code: finished, bad_input (not a
/// readable exo recording: the message names the file and what is wrong), io_error (the folder
/// could not be written).
int replay_recording(const ReplayOptions& options, std::ostream& out, std::ostream& err);

}  // namespace exo

#pragma once
/// exo-monitor --replay run.mcap: the monitor again, offline. It reads a recording (run_recorder.h),
/// builds the same MonitorCore from the scenario and settings recorded first, feeds it the batches
/// in the order the live monitor logged them, with the clock offsets it used at those points and
/// the peers' statuses its summary was built from, ends the run as the recording says it ended,
/// and writes the run folder: the same series.csv and summary.json as the live run.

#include <filesystem>
#include <ostream>

#include "live_server/live_server.h"

namespace exo {

struct ReplayOptions {
  std::filesystem::path recording;  ///< run.mcap
  std::filesystem::path output;     ///< the run folder to write; empty: replay/ beside the recording
  /// --serve: the live view plays the run to this (started) server, as the live monitor would,
  /// and keeps serving after the end until SIGINT/SIGTERM. Null: no live view. Not owned.
  live::LiveServer* serve = nullptr;
  double speed = 1.0;  ///< with serve: 1 = the run's own pace, 2 = twice as fast, 0 = as fast as possible
};

/// Replays and writes the folder; returns the process's exit code: finished (also when stopped
/// while serving after the end), bad_input (not a readable exo recording: the message names the
/// file and what is wrong), io_error (the folder could not be written), interrupted (stopped
/// during the playback).
int replay_recording(const ReplayOptions& options, std::ostream& out, std::ostream& err);

}  // namespace exo

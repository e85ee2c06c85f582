# The live channels: schemas, encoders (checked by an independent CDR decoder and nlohmann's JSON
# parser) and the Foxglove layout against the channel table; then the messages built from
# records, histograms and statuses, and the publisher on a LiveServer. Two binaries, as each
# replaces operator new once (allocation_guard.h).
exo_unit_test(live_channels_codec_test SOURCES channel_codec_test.cpp layout_test.cpp
  DEPS exo::live_channels nlohmann_json::nlohmann_json)
exo_unit_test(live_channels_publisher_test SOURCES channel_inputs_test.cpp live_publisher_test.cpp
  DEPS exo::live_channels exo::run_output exo::scenario exo::closed_loop)

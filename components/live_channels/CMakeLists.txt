# The live channels exo-monitor publishes (docs/live_channels.md): one table of message structs,
# the ros2msg and JSON Schema texts, CDR and JSON encoders into fixed buffers, and the publisher
# that registers and feeds them on a LiveServer. Needs the generated sample classes
# (exo::idl_types, Fast CDR only) for SampleLog and ProcessStatus, so it is built with EXO_BUILD_DDS.
exo_component(live_channels SOURCES channel_codec.cpp channel_table.cpp channel_inputs.cpp live_publisher.cpp
  PUBLIC_DEPS exo::closed_loop exo::metrics exo::live_server exo::idl_types exo::serialize
  PRIVATE_DEPS fmt::fmt)

# Glue shared by the four DDS processes: IDL <-> math conversions, the common command line, the
# status heartbeat and peer tracking. Includes Fast DDS (through dds_transport), so it is built
# only with EXO_BUILD_DDS; the math never depends on it.
exo_component(process_support SOURCES wire.cpp node.cpp realtime_sample_log.cpp
  PUBLIC_DEPS exo::closed_loop exo::dds_transport exo::realtime exo::scenario
  PRIVATE_DEPS CLI11::CLI11)

# Real-time process helpers: scheduling/affinity/mlock/DMA-latency options with
# fallbacks and their one command-line spelling, the absolute-time ticker, CLOCK_MONOTONIC, and
# the SIGINT/SIGTERM stop flag, the host's boot id. No DDS.
exo_component(realtime SOURCES realtime_options.cpp realtime_cli.cpp periodic_ticker.cpp stop_signal.cpp boot_id.cpp
  PRIVATE_DEPS CLI11::CLI11)

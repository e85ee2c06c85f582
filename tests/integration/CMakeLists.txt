# Integration tests start real executables (label: integration).
add_subdirectory(simulator)
add_subdirectory(launcher)
add_subdirectory(distributed)
add_subdirectory(report)

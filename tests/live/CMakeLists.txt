# Live tests: exo's servers against the real third-party clients they are for (label live).
add_subdirectory(foxglove)

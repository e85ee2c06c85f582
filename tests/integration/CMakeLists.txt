# Integration tests start real executables (label: integration).
add_subdirectory(simulator)
add_subdirectory(launcher)
add_subdirectory(distributed)
add_subdirectory(security)    # DDS Security: real processes, a rogue, a capture of the network (label security)
add_subdirectory(multihost)   # exo-launch over ssh into network namespaces (label multihost)
add_subdirectory(package)     # the Debian package, unpacked and run
add_subdirectory(report)
add_subdirectory(repository)  # label repository: no tracked file cites a path outside the repository

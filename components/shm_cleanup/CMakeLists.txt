# Removal of stale Fast DDS shared-memory files (no Fast DDS needed): used by dds_transport, the
# launcher and the floor benchmark.
exo_component(shm_cleanup SOURCES shm_cleanup.cpp)

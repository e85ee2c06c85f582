# The only library that includes Fast DDS (besides the process mains). Needs the generated types
# (exo::idl, from idl/) and the QoS profiles file, whose source-tree path is the default.
exo_component(dds_transport
  SOURCES participant.cpp endpoint.cpp participant_scan.cpp abandoned_shared_memory.cpp transport_choice.cpp
          transport_qos.cpp wire_capture.cpp
  PUBLIC_DEPS exo::idl exo::process_support fastrtps fastcdr
  PRIVATE_DEPS exo::shm_cleanup exo::realtime exo::dds_security)
target_compile_definitions(exo_dds_transport PRIVATE
  EXO_QOS_DEFAULT_FILE="${PROJECT_SOURCE_DIR}/idl/qos_profiles.xml")
# The build identity every participant announces (participant.h build_identity()): the version and
# the IDL's hash, re-read whenever the IDL changes.
file(SHA256 ${PROJECT_SOURCE_DIR}/idl/exo.idl exo_idl_sha256)
string(SUBSTRING ${exo_idl_sha256} 0 12 exo_idl_hash)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/idl/exo.idl)
target_compile_definitions(exo_dds_transport PRIVATE
  EXO_BUILD_IDENTITY="exo ${PROJECT_VERSION} idl ${exo_idl_hash}")

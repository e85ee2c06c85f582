# Operator tools: small programs beside the processes (they use the project's DDS layer).
if(EXO_BUILD_DDS)
  add_subdirectory(exo-estop)
  add_subdirectory(exo-doctor)
  add_subdirectory(exo-security)
endif()

# The wire contract: IDL compiled by fastddsgen at BUILD time into the build tree, and
# the QoS profiles every process reads. Nothing generated lands in the source tree.

find_program(EXO_FASTDDSGEN fastddsgen REQUIRED)

# exo_idl_library(<target> IDL <file.idl>... [HEADER_DIR <dir>])
#   Runs fastddsgen on each IDL into ${CMAKE_CURRENT_BINARY_DIR}/generated/<dir> (default: the
#   target name) and compiles the sample classes into <target>_types (Fast CDR only) and their
#   TopicDataTypes into <target> (Fast DDS), aliases exo::<target
#   without its "exo_" prefix>. Consumers include "<dir>/<name>.h" and "<dir>/<name>PubSubTypes.h";
#   the generated headers are SYSTEM includes so their warnings stay out of exo's builds.
function(exo_idl_library target)
  cmake_parse_arguments(ARG "" "HEADER_DIR" "IDL" ${ARGN})
  if(NOT ARG_IDL)
    message(FATAL_ERROR "exo_idl_library(${target}): no IDL files given")
  endif()
  if(NOT ARG_HEADER_DIR)
    set(ARG_HEADER_DIR ${target})
  endif()
  set(include_root ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(out_dir ${include_root}/${ARG_HEADER_DIR})

  set(generated_types)
  set(generated_pubsub)
  foreach(idl IN LISTS ARG_IDL)
    get_filename_component(idl_path ${idl} ABSOLUTE)
    get_filename_component(idl_name ${idl} NAME_WE)
    # What fastddsgen 2.3 emits for <name>.idl without -example/-typeobject.
    set(outputs
      ${out_dir}/${idl_name}.h
      ${out_dir}/${idl_name}.cxx
      ${out_dir}/${idl_name}PubSubTypes.h
      ${out_dir}/${idl_name}PubSubTypes.cxx)
    add_custom_command(
      OUTPUT ${outputs}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
      COMMAND ${EXO_FASTDDSGEN} -replace -d ${out_dir} ${idl_path}
      DEPENDS ${idl_path}
      COMMENT "fastddsgen ${idl_name}.idl"
      VERBATIM)
    list(APPEND generated_types ${out_dir}/${idl_name}.cxx)
    list(APPEND generated_pubsub ${out_dir}/${idl_name}PubSubTypes.cxx)
  endforeach()

  # Two libraries: <target>_types holds the plain sample classes (Fast CDR only), so pure cores
  # can use the wire types without Fast DDS; <target> adds the TopicDataTypes (Fast DDS).
  string(REGEX REPLACE "^exo_" "" alias_name ${target})
  add_library(${target}_types STATIC ${generated_types})
  add_library(exo::${alias_name}_types ALIAS ${target}_types)
  target_include_directories(${target}_types SYSTEM PUBLIC ${include_root} PRIVATE ${out_dir})
  target_link_libraries(${target}_types PUBLIC fastcdr)
  target_compile_features(${target}_types PUBLIC cxx_std_20)
  add_library(${target} STATIC ${generated_pubsub})
  add_library(exo::${alias_name} ALIAS ${target})
  target_include_directories(${target} SYSTEM PRIVATE ${out_dir})
  target_link_libraries(${target} PUBLIC ${target}_types fastrtps)
  # Generated code: no exo::warnings on purpose.
  set_target_properties(${target}_types ${target} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

exo_idl_library(exo_idl IDL exo.idl HEADER_DIR exo_msgs)
# idl/qos_profiles.xml is read at run time (components/dds_transport defines EXO_QOS_DEFAULT_FILE).

# The IDL's text as a C++ string (exo_msgs/exo_idl_text.h, exo::idl_text): a recording names its
# types by their IDL (MCAP schema encoding "omgidl"), so a reader decodes them with no other file.
# Written at configure time; CMake re-configures when exo.idl changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/exo.idl exo_idl_text)
string(FIND "${exo_idl_text}" ")exo_idl\"" exo_idl_delimiter_found)
if(NOT exo_idl_delimiter_found EQUAL -1)
  message(FATAL_ERROR "idl/exo.idl contains the raw-string delimiter )exo_idl\"")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exo.idl)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated_text/exo_msgs/exo_idl_text.h
  CONTENT "#pragma once\n// Generated from idl/exo.idl at configure time.\n#include <string_view>\nnamespace exo_msgs {\ninline constexpr std::string_view exo_idl_text = R\"exo_idl(@exo_idl_text@)exo_idl\";\n}\n"
  @ONLY)
add_library(exo_idl_text INTERFACE)
add_library(exo::idl_text ALIAS exo_idl_text)
target_include_directories(exo_idl_text INTERFACE ${CMAKE_CURRENT_BINARY_DIR}/generated_text)

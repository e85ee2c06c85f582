# MCAP recording (writer, reader, chunk compression): no DDS. zstd and lz4 are optional; without
# one, asking for it is an error at McapWriter construction (compression_available() says).
pkg_check_modules(EXO_ZSTD IMPORTED_TARGET libzstd)
pkg_check_modules(EXO_LZ4 IMPORTED_TARGET liblz4)

set(exo_mcap_compression_libs "")
if(EXO_ZSTD_FOUND)
  list(APPEND exo_mcap_compression_libs PkgConfig::EXO_ZSTD)
else()
  message(WARNING "libzstd not found (apt-get install libzstd-dev): exo_mcap builds without zstd chunks")
endif()
if(EXO_LZ4_FOUND)
  list(APPEND exo_mcap_compression_libs PkgConfig::EXO_LZ4)
else()
  message(WARNING "liblz4 not found (apt-get install liblz4-dev): exo_mcap builds without lz4 chunks")
endif()

exo_component(mcap SOURCES crc32.cpp byte_sink.cpp compression.cpp mcap_writer.cpp mcap_reader.cpp
  PRIVATE_DEPS ${exo_mcap_compression_libs})
target_compile_features(exo_mcap PUBLIC cxx_std_20)
target_compile_definitions(exo_mcap PRIVATE
  $<$<BOOL:${EXO_ZSTD_FOUND}>:EXO_MCAP_HAVE_ZSTD> $<$<BOOL:${EXO_LZ4_FOUND}>:EXO_MCAP_HAVE_LZ4>)

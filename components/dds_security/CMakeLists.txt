# The DDS Security keystore: making, renewing and checking it (OpenSSL; no DDS). The processes
# check their files with it before Fast DDS loads them, so a refusal names the file.
find_package(OpenSSL 3 REQUIRED)
exo_component(dds_security
  SOURCES keystore.cpp pki.cpp
  PRIVATE_DEPS OpenSSL::Crypto)

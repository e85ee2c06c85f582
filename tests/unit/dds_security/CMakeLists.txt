# The keystore: made, checked and refused as a participant would load it (real files, real OpenSSL).
exo_unit_test(keystore_test SOURCES keystore_test.cpp DEPS exo::dds_security)

# hilt against Modbus software it did not write (Debian's python3-pymodbus; skipped without it).
hilt_test(interop_pymodbus_unit_test SOURCES pymodbus_unit_test.cpp LIBS hilt::rins_io
  LABELS integration RUNS_HILT TIMEOUT 300)
# hilt's ACL driver against an ACL responder written from the ICD's part B alone (system Python).
hilt_test(interop_acl_responder_test SOURCES acl_responder_test.cpp LIBS hilt::turntable
  LABELS integration)
# A pymodbus host writing the TT-MB-1 heartbeat: hilt run refuses before enabling anything.
hilt_test(interop_foreign_master_test SOURCES foreign_master_test.cpp LIBS hilt::station hilt::db
  hilt::turntable LABELS integration RUNS_HILT)

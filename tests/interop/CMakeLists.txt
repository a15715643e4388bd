# hilt against Modbus software it did not write (Debian's python3-pymodbus; skipped without it).
hilt_test(interop_pymodbus_unit_test SOURCES pymodbus_unit_test.cpp LIBS hilt::rins_io
  LABELS integration RUNS_HILT TIMEOUT 300)

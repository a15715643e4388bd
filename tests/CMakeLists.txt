include(GoogleTest)
# One folder per library, plus harness/ (the executable's parts), integration/ and architecture/
# (docs/architecture.md against the sources), interop/ (third-party Modbus peers); support/ is
# hilt::test_support, which every test links.
add_subdirectory(support)
add_subdirectory(core)
add_subdirectory(rins_io)
add_subdirectory(sim)
add_subdirectory(turntable)
add_subdirectory(estimation)
add_subdirectory(db)
add_subdirectory(fleet)
add_subdirectory(procedures)
add_subdirectory(harness)
add_subdirectory(panel)
add_subdirectory(integration)
add_subdirectory(interop)
add_subdirectory(browser)
add_subdirectory(architecture)

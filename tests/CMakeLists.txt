include(GoogleTest)
# One folder per library, plus integration/ (each added as its library lands).
add_subdirectory(core)
add_subdirectory(rins_io)
add_subdirectory(db)
add_subdirectory(sim)
add_subdirectory(estimation)
add_subdirectory(turntable)
add_subdirectory(harness)

# Google Benchmark programs, one per library that has a performance target.
hilt_bench(rins_io_bench SOURCES rins_io_bench.cpp LIBS hilt::rins_io)
hilt_bench(sim_bench SOURCES sim_bench.cpp LIBS hilt::sim)
hilt_bench(estimation_bench SOURCES estimation_bench.cpp LIBS hilt::estimation)
target_compile_definitions(estimation_bench PRIVATE HILT_EXE="$<TARGET_FILE:hilt>")
add_dependencies(estimation_bench hilt)
hilt_bench(db_bench SOURCES db_bench.cpp LIBS hilt::db hilt::report)
hilt_bench(run_bench SOURCES run_bench.cpp LIBS hilt::run)
hilt_bench(fleet_bench SOURCES fleet_bench.cpp ../tests/support/postgres_server.cpp LIBS hilt::fleet hilt::report)

# Google Benchmark programs, one per library that has a performance target.
hilt_bench(rins_io_bench SOURCES rins_io_bench.cpp LIBS hilt::rins_io)
hilt_bench(sim_bench SOURCES sim_bench.cpp LIBS hilt::sim)
hilt_bench(db_bench SOURCES db_bench.cpp LIBS hilt::db)

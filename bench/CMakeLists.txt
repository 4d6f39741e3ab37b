# Benchmarks: never run as tests (tests never fail because a machine is slow).
add_executable(quicksand_bench_run quicksand_bench_run.cpp)
target_link_libraries(quicksand_bench_run PRIVATE quicksand_engine CLI11::CLI11 nlohmann_json::nlohmann_json quicksand_warnings)

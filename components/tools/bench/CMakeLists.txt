# stance-bench: Phase I + Phase II timing, pivots, allocations and answer
# checks on synthetic problems, side by side with Ipopt and ODE's Dantzig.
# alloc_counter.cpp replaces operator new and interposes malloc in this
# binary only (never link it into a library).
add_executable(stance-bench
  stance_bench.cpp
  bench_run.cpp
  bench_check.cpp
  bench_report.cpp
  alloc_counter.cpp)
target_link_libraries(stance-bench PRIVATE
  stance_contact stance_synthetic stance_reference
  nlohmann_json::nlohmann_json CLI11::CLI11)

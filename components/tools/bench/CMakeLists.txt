# stance-bench: Phase I + Phase II timing, pivots, allocations and answer
# checks on synthetic problems, side by side with Ipopt and ODE's Dantzig.
# stance_allocation_counter (components/core) counts heap allocations per tick.
add_executable(stance-bench
  stance_bench.cpp
  bench_run.cpp
  bench_check.cpp
  bench_report.cpp
  bench_plot.cpp)
target_link_libraries(stance-bench PRIVATE
  stance_contact stance_synthetic stance_reference stance_allocation_counter
  nlohmann_json::nlohmann_json CLI11::CLI11)

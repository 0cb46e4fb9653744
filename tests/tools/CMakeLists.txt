# Command-line behaviour of stance-solve and stance-bench: outputs, exit codes, error messages.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/expect.sh)
set(DATA ${CMAKE_SOURCE_DIR}/tests/data)
# Label "cli"; the programs they run are dependencies of the target
# stance-cli-tests (deploy/sanitize.sh builds it beside stance-unit-tests).
function(stance_cli_test name code out_re err_re)
  add_test(NAME ${name} COMMAND ${EXPECT} ${code} "${out_re}" "${err_re}" -- ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS cli)
endfunction()
add_custom_target(stance-cli-tests)
add_dependencies(stance-cli-tests stance-solve)
if(STANCE_WITH_DDS)
  add_dependencies(stance-cli-tests stance-drive stance-estimator)
endif()
if(TARGET stance-bench)
  add_dependencies(stance-cli-tests stance-bench)
endif()

set(SOLVE $<TARGET_FILE:stance-solve>)
stance_cli_test(stance_solve.help 0 "Usage:.*SUBCOMMAND" "" ${SOLVE} --help)
stance_cli_test(stance_solve.lcp_textbook 0 "\"status\":\"solved\".*\"z\":\\[1\\.333333333333333[0-9]*,2\\.333333333333333" ""
                ${SOLVE} lcp ${DATA}/lcp/textbook_2x2.lcp)
stance_cli_test(stance_solve.lcp_infeasible 1 "\"status\":\"ray_termination\"" "" ${SOLVE} lcp ${DATA}/lcp/infeasible_psd.lcp)
stance_cli_test(stance_solve.lcp_pivot_cap 1 "\"pivots\":100,.*\"status\":\"pivot_cap\"" ""
                ${SOLVE} lcp ${DATA}/lcp/murty_12.lcp --max-pivots 100)
stance_cli_test(stance_solve.lcp_murty_exponential 0 "\"pivots\":4096,.*\"status\":\"solved\"" ""
                ${SOLVE} lcp ${DATA}/lcp/murty_12.lcp --max-pivots 10000)
stance_cli_test(stance_solve.lcp_repeat 0 "\"timing\":\\{\"max_s\":[0-9.e-]+,\"median_s\":[0-9.e-]+,\"min_s\":[0-9.e-]+,\"repeat\":20\\}" ""
                ${SOLVE} lcp ${DATA}/lcp/textbook_2x2.lcp --repeat 20)
stance_cli_test(stance_solve.lcp_bad_row 2 "" "bad_row\\.lcp:4: expected 3 numbers in row 2 of M, got 2" ${SOLVE} lcp ${DATA}/lcp/bad_row.lcp)
stance_cli_test(stance_solve.lcp_bad_token 2 "" "bad_token\\.lcp:3: 'x' is not a finite number" ${SOLVE} lcp ${DATA}/lcp/bad_token.lcp)
stance_cli_test(stance_solve.lcp_missing_q 2 "" "missing_q\\.lcp:4: end of input: expected q" ${SOLVE} lcp ${DATA}/lcp/missing_q.lcp)
# A size the file does not back: refused at the first short row, nothing allocated for 40000².
stance_cli_test(stance_solve.lcp_claimed_size 2 "" "huge_n\\.lcp:2: expected 40000 numbers in row 1 of M, got 2" ${SOLVE} lcp ${DATA}/lcp/huge_n.lcp)
stance_cli_test(stance_solve.lcp_missing_file 2 "" "no_such\\.lcp:0: cannot open file" ${SOLVE} lcp ${DATA}/lcp/no_such.lcp)
stance_cli_test(stance_solve.contact_quadruped 0 "\"phase1\":.*\"status\":\"solved\".*\"phase2\":.*\"status\":\"solved\"" ""
                ${SOLVE} contact ${DATA}/contact/point_foot_quadruped.json)
stance_cli_test(stance_solve.contact_quadruped_dense_form 0 "\"phase1_lcp_form\":\"dense\".*\"status\":\"solved\"" ""
                ${SOLVE} contact ${DATA}/contact/point_foot_quadruped.json --lcp-form dense)
stance_cli_test(stance_solve.contact_phase2_by_lemke 0 "\"method\":\"lemke\".*\"status\":\"solved\"" ""
                ${SOLVE} contact ${DATA}/contact/point_foot_quadruped.json --phase2-method lemke)
stance_cli_test(stance_solve.contact_bad_lcp_form 2 "" "--lcp-form: Check sparse value"
                ${SOLVE} contact ${DATA}/contact/point_foot_quadruped.json --lcp-form sparse)
stance_cli_test(stance_solve.contact_bad_phase2_method 2 "" "--phase2-method: Check simplex value"
                ${SOLVE} contact ${DATA}/contact/point_foot_quadruped.json --phase2-method simplex)
stance_cli_test(stance_solve.contact_bad_field 2 "" "bad_contact\\.json: field 'contacts\\[1\\]\\.n': expected 18 numbers, got 17"
                ${SOLVE} contact ${DATA}/contact/bad_contact.json)
stance_cli_test(stance_solve.contact_bad_syntax 2 "" "bad_syntax\\.json: .*parse error.*line 3" ${SOLVE} contact ${DATA}/contact/bad_syntax.json)
# A number beyond double's range used to abort (nlohmann's out_of_range.406 escaped).
stance_cli_test(stance_solve.contact_number_overflow 2 "" "number_overflow\\.json: line 3, column 8: number 1e400 is beyond the range of a double"
                ${SOLVE} contact ${DATA}/contact/number_overflow.json)
stance_cli_test(stance_solve.bad_flag 2 "" "" ${SOLVE} lcp ${DATA}/lcp/textbook_2x2.lcp --repeat 0)

# stance-bench's JSON records (issue 2's contract) on a short run: both Phase I
# forms side by side, every answer checked (exit 0 only when all passed).
if(TARGET stance-bench)
  set(BENCH $<TARGET_FILE:stance-bench>)
  stance_cli_test(stance_bench.json_records 0
                  "\"solver\": \"lemke_dense\""
                  "" ${BENCH} --json --no-reference --ticks 200 --contact-ticks 50 --contacts 4,8)
  # --runs: the same deterministic loop three times (the field exists only
  # with runs > 1), each tick's fastest kept.
  stance_cli_test(stance_bench.runs_repeat_the_same_solves 0
                  "\"ticks_with_different_pivots\": 0,"
                  "" ${BENCH} --json --no-reference --cases contacts --contacts 8 --contact-ticks 50 --runs 3)
  # same_tick: one tick repeated as often as the case has ticks; every repeat
  # must do the first's work (else it counts as a failure and exits 1).
  stance_cli_test(stance_bench.same_tick_repeats_identical_work 0
                  "\"repeats_with_different_pivots\": 0,"
                  "" ${BENCH} --json --no-reference --cases contacts --contacts 8 --contact-ticks 50)
  stance_cli_test(stance_bench.first_tick_split_off 0
                  "\"max_after_first_tick_us\": [0-9]"
                  "" ${BENCH} --json --no-reference --cases contacts --contacts 4 --contact-ticks 20)
  # --plot: the per-tick CSV, the gnuplot script and a PNG that gnuplot did
  # write (stance-bench checks it is there and not empty before saying so).
  stance_cli_test(stance_bench.plot_writes_png 0 ""
                  "plot: .*bench_ticks\\.png$"
                  ${BENCH} --no-reference --cases contacts --contacts 4 --contact-ticks 20
                  --plot ${CMAKE_CURRENT_BINARY_DIR}/bench_ticks.png)
  stance_cli_test(stance_bench.ticks_csv_unwritable 3 "" "no_such_dir/ticks\\.csv: cannot open for writing"
                  ${BENCH} --no-reference --cases contacts --contacts 4 --contact-ticks 5
                  --ticks-csv ${CMAKE_CURRENT_BINARY_DIR}/no_such_dir/ticks.csv)
  stance_cli_test(stance_bench.json_file_unwritable 3 "" "no_such_dir/records\\.json: cannot write"
                  ${BENCH} --no-reference --cases contacts --contacts 4 --contact-ticks 5
                  --json-file ${CMAKE_CURRENT_BINARY_DIR}/no_such_dir/records.json)
  stance_cli_test(stance_bench.runs_must_be_positive 2 "" "--runs" ${BENCH} --runs 0)
  stance_cli_test(stance_bench.bad_option 2 "" "--bogus" ${BENCH} --bogus)
  stance_cli_test(stance_bench.help 0 "Usage:" "" ${BENCH} --help)
endif()

if(NOT STANCE_WITH_DDS)
  return()
endif()
# stance-drive (issue 16): --help, and bad flags exit 2 naming the flag before any DDS.
set(DRIVE $<TARGET_FILE:stance-drive>)
# (expect.sh matches line by line: one regex per flag.)
stance_cli_test(stance_drive.help 0 "Usage:.*stance-drive" "" ${DRIVE} --help)
stance_cli_test(stance_drive.help_gait 0 "--gait TEXT:\\{crawl,stand,trot\\}" "" ${DRIVE} --help)
stance_cli_test(stance_drive.help_no_stop 0 "--no-stop-on-exit +Do not send a stop on exit" "" ${DRIVE} --help)
stance_cli_test(stance_drive.bad_gait 2 "" "--gait: walk not in" ${DRIVE} --gait walk)
stance_cli_test(stance_drive.speed_with_stand 2 "" "--speed/--lateral/--yaw-rate: gait stand does not move"
                ${DRIVE} --gait stand --speed 0.3)
stance_cli_test(stance_drive.non_finite_speed 2 "" "--speed: not a finite number" ${DRIVE} --speed nan)
stance_cli_test(stance_drive.bad_rate 2 "" "--rate" ${DRIVE} --rate 0)
stance_cli_test(stance_drive.negative_height 2 "" "--height" ${DRIVE} --height -0.1)
stance_cli_test(stance_drive.unknown_flag 2 "" "--sped" ${DRIVE} --sped 0.3)
stance_cli_test(stance_drive.missing_qos_file 3 "" "QoS profiles file not found" ${DRIVE} --qos /nonexistent/qos.xml --duration 0.1)
# stance-estimator's walk flags (issue 16): checked against the robot config before any DDS.
set(ESTIMATOR $<TARGET_FILE:stance-estimator>)
stance_cli_test(stance_estimator.help_motion 0 "--motion TEXT:\\{crawl,stand,sway,trot\\}" "" ${ESTIMATOR} --help)
stance_cli_test(stance_estimator.help_command_timeout 0 "--command-timeout FLOAT:NONNEGATIVE=0.5" "" ${ESTIMATOR} --help)
stance_cli_test(stance_estimator.speed_without_walk 2 "" "--speed: the motion is stand; it needs a walk"
                ${ESTIMATOR} --speed 0.3)
stance_cli_test(stance_estimator.speed_over_limit 2 "" "--speed: 5 is outside ±0.6"
                ${ESTIMATOR} --motion trot --speed 5)
stance_cli_test(stance_estimator.yaw_rate_over_limit 2 "" "--yaw-rate: -3 is outside ±1"
                ${ESTIMATOR} --motion crawl --yaw-rate -3)
stance_cli_test(stance_estimator.negative_command_timeout 2 "" "--command-timeout" ${ESTIMATOR} --command-timeout -1)

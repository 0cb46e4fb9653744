# Launched multi-process tests: deploy/stance-launch starts the DDS component
# set (the stance-* node programs), the scripts assert on the launcher's
# launch.json, the simulator's summary.json and the stages' logs
# (docs/launch.md). RUN_SERIAL: they are timing-sensitive and the machine
# may have two cores. Each test has its own DDS domain (40 + offset).
set(IT ${CMAKE_CURRENT_SOURCE_DIR})
if(TARGET stance-sim)
  set(STANCE_NODE_BIN $<TARGET_FILE_DIR:stance-sim>)
else()
  # The nodes are not part of this build (yet): the tests fail, saying so.
  set(STANCE_NODE_BIN ${CMAKE_BINARY_DIR}/bin)
endif()

# The launcher's config checks and --dry-run: no processes, no DDS.
add_test(NAME integration.launch_config_errors COMMAND bash ${IT}/launch_config_errors.sh)
set_tests_properties(integration.launch_config_errors PROPERTIES TIMEOUT 60 LABELS "integration;launch")

# lib.sh itself: a launched test with a failed check cannot exit 0.
add_test(NAME integration.lib_self_test COMMAND bash ${IT}/lib_self_test.sh)
set_tests_properties(integration.lib_self_test PROPERTIES TIMEOUT 60 LABELS "integration")

# stance-launch --emit-systemd: the units of a set, verified by systemd-analyze.
add_test(NAME integration.emit_systemd COMMAND bash ${IT}/emit_systemd.sh ${STANCE_NODE_BIN})
set_tests_properties(integration.emit_systemd PROPERTIES TIMEOUT 120 LABELS "integration;launch")

function(stance_launch_test name offset timeout)
  add_test(NAME integration.${name} COMMAND bash ${ARGN} --bin ${STANCE_NODE_BIN} --domain ${offset})
  set_tests_properties(integration.${name} PROPERTIES
    TIMEOUT ${timeout} RUN_SERIAL TRUE LABELS "integration;launch" SKIP_RETURN_CODE 77)
endfunction()

stance_launch_test(set_stands_lockstep 0 300 ${IT}/set_stands_lockstep.sh)
stance_launch_test(kill_phase1 1 400 ${IT}/kill_stage.sh phase1)
stance_launch_test(kill_phase2 2 400 ${IT}/kill_stage.sh phase2)
stance_launch_test(kill_estimator 3 400 ${IT}/kill_stage.sh estimator)
stance_launch_test(kill_actuation 4 400 ${IT}/kill_stage.sh actuation)
stance_launch_test(netns_udp 5 300 ${IT}/netns_udp.sh)

# Failover (issue 5): kill -9 of each primary stage with a hot standby
# running (failover.sh, domain offsets 6-9). Hot swap (issue 5): each stage
# replaced by a new instance while the robot stands (hot_swap.sh, 10-13).
# Label "retry": timing-sensitive on a 2-core machine; deploy/run-tests.sh
# gives them a second attempt, printing the first one's failure
# (docs/benchmarks.md, "Flaky tests").
set(offset 6)
foreach(scenario failover hot_swap)
  foreach(stage estimator phase1 phase2 actuation)
    stance_launch_test(${scenario}_${stage} ${offset} 300 ${IT}/${scenario}.sh ${stage})
    set_property(TEST integration.${scenario}_${stage} APPEND PROPERTY LABELS retry)
    math(EXPR offset "${offset} + 1")
  endforeach()
endforeach()

# A hung stage (issue 19): each primary frozen with SIGSTOP for 0.5 s in the
# failover set; its standby takes over and keeps the input when the primary
# is continued (freeze_stage.sh, offsets 31-34). No failure, no switch: the
# failover set beside a busy core (failover_busy.sh, 35). Label "retry" as
# the failover tests.
set(offset 31)
foreach(stage estimator phase1 phase2 actuation)
  stance_launch_test(freeze_${stage} ${offset} 300 ${IT}/freeze_stage.sh ${stage})
  set_property(TEST integration.freeze_${stage} APPEND PROPERTY LABELS retry)
  math(EXPR offset "${offset} + 1")
endforeach()
stance_launch_test(failover_busy 35 300 ${IT}/failover_busy.sh)
set_property(TEST integration.failover_busy APPEND PROPERTY LABELS retry)

# stance-spy against a running set; record, replay, compare (issue 5).
stance_launch_test(spy_record_replay 14 300 ${IT}/spy_record_replay.sh)

# A participant joining a running set over UDP finds it within a second
# (the QoS's 250 ms announcement period; docs/topics.md, "Discovery").
stance_launch_test(join_running_set 15 300 ${IT}/join_running_set.sh)

# Driving the set (issue 16): stance-drive moves the trotting robot forward;
# a driver killed without its stop is timed out by the estimator.
stance_launch_test(drive_trot 16 120 ${IT}/drive_trot.sh)
stance_launch_test(drive_timeout 17 120 ${IT}/drive_timeout.sh)

# The paper's Fig. 5 and Table I, in process and on the set (issue 17).
stance_launch_test(reproduce_paper 18 600 ${IT}/reproduce_paper.sh)

# Soak (issue 19, item 5): deploy/soak.sh on the realtime set for
# STANCE_SOAK_MINUTES (1; 0 skips): it ran, its report exists, the robot stood.
# Domain offset 30. The memory verdict is printed, not asserted (1 min is noisy).
# Label "retry" too: the robot's stand on the realtime set depends on the
# host. On the CI machine (2026-12-24) a stall of 44 consecutive missed ticks
# (44 ms without a command, the simulator itself overran 13 times) swayed it
# to 10.5 mm and 1.09 degrees, past the 10 mm and 1 degree criteria.
stance_launch_test(soak 30 300 ${IT}/soak.sh)
set_property(TEST integration.soak APPEND PROPERTY LABELS soak retry)

# Every input program on mutated files (issue 19, item 1; deploy/fuzz-programs):
# 300 each here (at most 25 s a program, about 2 min on a loaded 2-core VM;
# the JSON lines say how many ran), 10^4 by hand (docs/robustness.md). No DDS.
add_test(NAME integration.fuzz_programs
  COMMAND python3 ${PROJECT_SOURCE_DIR}/deploy/fuzz-programs --count 300 --max-seconds 25 --jobs 2
    --bin ${STANCE_NODE_BIN} --out ${CMAKE_CURRENT_BINARY_DIR}/fuzz-programs)
set_tests_properties(integration.fuzz_programs PROPERTIES TIMEOUT 300 LABELS "integration;fuzz")

# Hostile samples (issue 18, item 3): a rogue writer at strength 10⁶ on each
# control topic for 1 s (stance-inject); no crash, no NaN torque, safe while
# it owns the topic, normal after, the robot stands.
set(HOSTILE_KINDS nan,inf,oversize,huge,past,future,burst)
stance_launch_test(hostile_robot_state 19 120 ${IT}/hostile_sample.sh robot_state ${HOSTILE_KINDS})
stance_launch_test(hostile_contact_problem 20 120 ${IT}/hostile_sample.sh contact_problem
  ${HOSTILE_KINDS},asymmetric,indefinite,mu)
stance_launch_test(hostile_phase1_solution 21 120 ${IT}/hostile_sample.sh phase1_solution ${HOSTILE_KINDS})
stance_launch_test(hostile_phase2_solution 22 120 ${IT}/hostile_sample.sh phase2_solution ${HOSTILE_KINDS})
stance_launch_test(hostile_joint_command 23 120 ${IT}/hostile_sample.sh joint_command ${HOSTILE_KINDS})

# DDS Security (issue 18, docs/security.md): the secured set stands; an
# outsider without credentials sees no topic and moves no motor; bad files and
# borrowed identities are refused by name; the observer reads only; nothing of
# the robot's state is in clear on the wire (tshark over UDP). Domain offsets
# 110-113 (domains 150-153 by default).
stance_launch_test(security_set_stands 110 120 ${IT}/security_set_stands.sh)
stance_launch_test(security_intruder 111 150 ${IT}/security_intruder.sh)
stance_launch_test(security_access 112 150 ${IT}/security_access.sh)
stance_launch_test(security_capture 113 150 ${IT}/security_capture.sh)
# Label "retry" too: in about one secured start in 40, one pair of stages never
# authenticated inside Fast DDS 2.9 (docs/security.md, "Seen twice"); each of
# these tests starts one or two secured sets.
foreach(t security_set_stands security_intruder security_access security_capture)
  set_property(TEST integration.${t} APPEND PROPERTY LABELS security retry)
endforeach()

# Faults with real processes (issue 19, item 4; docs/robustness.md "Faults"),
# domain offsets 24-26: 5 % loss and 1 ms delay on the netns link
# (deploy/link-fault: NFQUEUE, this kernel has no netem); the simulator
# killed and restarted mid-run (stance-launch --restart) while the controller
# stages run on; the log folder read-only or full before the start, and its
# disk filling up during a run. They need root (netns, iptables, mount):
# skipped (77) without.
stance_launch_test(netns_loss 24 300 ${IT}/netns_loss.sh)
stance_launch_test(sim_restart 25 300 ${IT}/sim_restart.sh)
# Label "retry", with kill_phase2: after a SIGKILL over shared memory, Fast DDS
# 2.9 once left a surviving participant deaf to one peer for the rest of the
# run (kill_phase2: Phase I stopped receiving problems, 2026-12-23; sim_restart:
# no controller stage received the restarted simulator's states for 30 s,
# 2026-12-24), each once in several fresh-clone runs and not reproduced here
# (docs/benchmarks.md, "Flaky tests"). A second failure in a row still fails.
set_property(TEST integration.sim_restart integration.kill_phase2 APPEND PROPERTY LABELS retry)
stance_launch_test(logs_unwritable 26 300 ${IT}/logs_unwritable.sh)
# A simulator alive long after its start timeout without the controller
# (starved): the launcher stops the set itself (issue 19), offset 36.
stance_launch_test(sim_start_stuck 36 150 ${IT}/sim_start_stuck.sh)
# A stage spinning under SCHED_FIFO is stopped by the kernel (RLIMIT_RTTIME,
# the set's rt_guard_s), offset 37; root (skipped, 77, without).
stance_launch_test(rt_guard 37 120 ${IT}/rt_guard.sh)
# A stage on a host reached by ssh (issue 22): sshd in a netns of the pair,
# offset 9; root (skipped, 77, without).
stance_launch_test(ssh_host 9 300 ${IT}/ssh_host.sh)
# The composed set (issue 21): stance-controller with the four controller
# stages, offset 10.
stance_launch_test(composed_set 10 120 ${IT}/composed_set.sh)

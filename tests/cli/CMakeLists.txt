# Every bad input of docs/input_validation.md as a test: the exact exit code and the one-line
# message (no WILL_FAIL: a test passes only on the documented code). Label `unit`.
set(RDV_PLAN $<TARGET_FILE:rdv_plan>)
set(SC ${PROJECT_SOURCE_DIR}/scenarios)
set(CASES ${CMAKE_CURRENT_SOURCE_DIR}/cases)
set(WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
file(MAKE_DIRECTORY ${WORK})

# rdv_cli_case(<name> <exit code> [ERR <regex>] [OUT <regex>] [STDIN <file>] [LINES <n>] [FIXTURE <f>]
#              COMMAND <program> <args...>)
function(rdv_cli_case name code)
  cmake_parse_arguments(C "" "ERR;OUT;STDIN;LINES;FIXTURE;TIMEOUT" "COMMAND" ${ARGN})
  set(defs -DCODE=${code})
  if(DEFINED C_ERR)
    list(APPEND defs "-DERR=${C_ERR}")
  endif()
  if(DEFINED C_OUT)
    list(APPEND defs "-DOUT=${C_OUT}")
  endif()
  if(DEFINED C_STDIN)
    list(APPEND defs -DSTDIN=${C_STDIN})
  endif()
  if(DEFINED C_LINES)
    list(APPEND defs -DLINES=${C_LINES})
  endif()
  add_test(NAME cli.input.${name}
           COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_exit.cmake -- ${C_COMMAND})
  set_tests_properties(cli.input.${name} PROPERTIES LABELS unit)
  if(DEFINED C_FIXTURE)
    set_tests_properties(cli.input.${name} PROPERTIES FIXTURES_REQUIRED ${C_FIXTURE})
  endif()
  if(DEFINED C_TIMEOUT)
    set_tests_properties(cli.input.${name} PROPERTIES TIMEOUT ${C_TIMEOUT})
  endif()
endfunction()

# ---- Scenarios that validate accepted before: now one line naming the field, exit 1.
# ---- --disturbance of simulate | evaluate | render: a bad spec, or one outside the scenario, exit 2.
rdv_cli_case(disturbance_bad_number 2 ERR "--disturbance: disturbance \"ugv_stop:abc:60\": T \\(stop start, sim time \\[s\\]\\) must be a number, got \"abc\""
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --disturbance ugv_stop:abc:60)
rdv_cli_case(disturbance_speed_nan 2 ERR "F \\(speed factor\\) must be a finite number, got nan"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --disturbance ugv_speed:nan)
rdv_cli_case(disturbance_outside_tour 2 ERR "--disturbance: disturbance \"extra_task:4:0:0\": K \\(tour node the UAV leaves\\) must be in \\[0, 3\\]"
  COMMAND ${RDV_PLAN} render --scenario ${SC}/toy.json --disturbance extra_task:4:0:0)
# uav_energy_bias_from:K:F (a headwind from tour node K on): a bad K or F, K outside the tour, given twice.
rdv_cli_case(disturbance_bias_from_bad_k 2 ERR "--disturbance: disturbance \"uav_energy_bias_from:x:1.05\": K \\(tour node the bias starts at\\) must be an integer in \\[0, 1000000\\], got \"x\""
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --disturbance uav_energy_bias_from:x:1.05)
rdv_cli_case(disturbance_bias_from_zero 2 ERR "disturbance \"uav_energy_bias_from:1:0\": F \\(energy factor\\) must be in .0, 10., got 0"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --disturbance uav_energy_bias_from:1:0)
rdv_cli_case(disturbance_bias_from_arity 2 ERR "disturbance \"uav_energy_bias_from:1\": expected uav_energy_bias_from:K:F \\(2 fields after \"uav_energy_bias_from:\"\\), got 1"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --disturbance uav_energy_bias_from:1)
rdv_cli_case(disturbance_bias_from_outside_tour 2 ERR "disturbance \"uav_energy_bias_from:4:1.05\": K \\(tour node the bias starts at\\) must be in \\[0, 3\\] for scenario \"toy\", got 4"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --disturbance uav_energy_bias_from:4:1.05)
rdv_cli_case(disturbance_bias_from_twice 2 ERR "disturbance \"uav_energy_bias_from:2:1.1\": uav_energy_bias_from is given twice"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --disturbance uav_energy_bias_from:1:1.05 --disturbance uav_energy_bias_from:2:1.1)
rdv_cli_case(learn_energy_bad 2 ERR "--learn-energy: maybe not in {on,conservative,off}"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --learn-energy maybe)

rdv_cli_case(recharge_1e300_validate 1 ERR "recharge_s: must be in .0, 86400. s, got 1e\\+300"
  COMMAND ${RDV_PLAN} validate --scenario ${CASES}/toy_recharge_1e300.json)
rdv_cli_case(recharge_1e300_solve 1 ERR "recharge_s: must be in .0, 86400. s, got 1e\\+300"
  COMMAND ${RDV_PLAN} solve --scenario ${CASES}/toy_recharge_1e300.json)
rdv_cli_case(recharge_1e300_simulate 1 ERR "recharge_s: must be in .0, 86400. s, got 1e\\+300"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_recharge_1e300.json)
rdv_cli_case(speed_1e-300 1 ERR "uav.speed_best_endurance_mps: must be in \\[0.1, 1000\\] m/s, got 1e-300"
  COMMAND ${RDV_PLAN} solve --scenario ${CASES}/toy_speed_1e-300.json)
rdv_cli_case(zero_length_legs 1 ERR "uav.tour\\[1\\]: leg 0 is 0 m long: consecutive tour points must be at least 0.01 m apart"
  COMMAND ${RDV_PLAN} solve --scenario ${CASES}/toy_zero_legs.json)
rdv_cli_case(zero_power 1 ERR "energy_model.power_coefficients: the power P\\(v, w\\) falls to 0 W .* it must stay >= 1 W"
  COMMAND ${RDV_PLAN} solve --scenario ${CASES}/toy_zero_power.json)
rdv_cli_case(resolution_1e-300 1 ERR "planning.ugv_position_resolution_m: must be in \\[0.001, 10000\\] m, got 1e-300"
  COMMAND ${RDV_PLAN} solve --scenario ${CASES}/toy_resolution_1e-300.json)
rdv_cli_case(coordinate_1e300 1 ERR "road_network.nodes\\[4\\].x: must be in \\[-1e\\+07, 1e\\+07\\] m, got 1e\\+300"
  COMMAND ${RDV_PLAN} validate --scenario ${CASES}/toy_coordinate_1e300.json)

# ---- evaluate with replanning (docs/evaluation.md): the replans whose budget was infeasible and
# the largest excess, in the text and in --json's replanning object (the announced-task replans
# alone: --learn-energy off, as learning the energy model adds replans of its own).
rdv_cli_case(evaluate_infeasible_replans 0 OUT "replans  60 in 60 trials .* 36 with an infeasible budget \\(the min-risk policy flew\\), largest excess over the budget 0\\.11357"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --delta 0.2 --trials 60 --seed 5 --disturbance new_task:1:2250:2000 --learn-energy off)
rdv_cli_case(evaluate_infeasible_replans_json 0 OUT "\"replanning\":\\{\"every\":0,\"infeasible_replans\":36,\"max_excess\":0\\.1135[0-9]+,\"replans\":60,"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --delta 0.2 --trials 60 --seed 5 --disturbance new_task:1:2250:2000 --json --learn-energy off)
rdv_cli_case(evaluate_learning_replans 0 OUT "learning [0-9]+ replans on the energy estimate. final multiplier estimate 1\\.0[0-9]+"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --trials 60 --seed 5 --disturbance uav_energy_bias:1.06 --learn-energy on)
rdv_cli_case(evaluate_learning_replans_json 0 OUT "\"learning\":\\{\"energy_mean_avg\":1\\.0[0-9]+,"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --trials 60 --seed 5 --disturbance uav_energy_bias:1.06 --json --learn-energy on)
rdv_cli_case(evaluate_no_infeasible_replans 0 OUT "replans  60 in 60 trials .* 0 with an infeasible budget \\(the min-risk policy flew\\)[^,]"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --delta 0.2 --trials 60 --seed 5 --disturbance new_task:2:2250:1000 --learn-energy off)

# ---- solve --from (docs/solver.md, "Replanning"): the situation file's fields, one line naming the field.
rdv_cli_case(from_ok 0 OUT "from            k = 2 at 400.000 s, 30000.0 J .level 10., risk budget 0.05"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_ok.json)
rdv_cli_case(from_budget_1p5 1 ERR "situation file .*from_toy_budget_1p5.json: risk_budget = 1.5 is outside \\[0, 1\\]"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_budget_1p5.json)
rdv_cli_case(from_no_time 1 ERR "situation file .*: missing field time_s"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_no_time.json)
rdv_cli_case(from_bad_node 1 ERR "situation file .*: ugv.edge\\[1\\]: unknown road node \"r99\""
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_bad_node.json)
rdv_cli_case(from_missing_file 1 ERR "situation file .*no_such_situation.json: cannot open"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/no_such_situation.json)
rdv_cli_case(from_with_delta 2 ERR "--from takes the risk budget from the situation file's risk_budget, not --delta"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_ok.json --delta 0.1)
# The optional "known" object: announced task points and the UGV's patrol factor (planner::KnownChanges).
rdv_cli_case(from_known_ok 0 OUT "known           tasks new_task:2:2250:1000, UGV patrol factor 0.9\n.*expected time   805.902 s"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_known_ok.json)
rdv_cli_case(from_known_factor_3 1 ERR "situation file .*from_toy_known_factor_3.json: known.ugv_patrol_factor = 3 is outside \\[0, 2.0\\]"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_known_factor_3.json)
rdv_cli_case(from_known_extra_task 1 ERR "situation file .*: known.tasks\\[0\\]: \"extra_task:2:2250:1000\" is not an announced task point \\(new_task:K:X:Y\\)"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_known_extra_task.json)
rdv_cli_case(from_known_past_task 1 ERR "situation file .*: known.tasks\\[0\\]: \"new_task:1:2250:1000\" is on the leg from tour node 1, before the situation's k = 2"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_known_past_task.json)
rdv_cli_case(from_budget_0_infeasible 3 ERR "infeasible: risk_budget = 0 is below the smallest achievable risk [0-9.e-]+ from that state"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --from ${CASES}/from_toy_budget_0.json)

# ---- Sizes: estimated before anything is allocated, one line with the size and the way out.
rdv_cli_case(battery_levels_100000 1
  ERR "model too large: 100000 battery levels give an estimated .* states and .* LP nonzeros, about .* GiB to solve, above --max-memory 4.00 GiB; use fewer --battery-levels, or raise --max-memory"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/isr_paper.json --battery-levels 100000 --max-memory 4G)
# ---- Time: the same pilots estimate the solve's time; --max-time refuses one estimated above it
# (exit 1, one line naming the estimate and the limit, nothing on stdout). The motivating case:
# toy at 100 000 levels passes the memory guard and ran silently for minutes.
rdv_cli_case(max_time_toy_100000 1
  ERR "^rdv_plan: error: solve too long: 100000 battery levels give an estimated .* states and .* transitions, an estimated [0-9.]+ min to solve \\(certified by the dual bound on this machine; docs/input_validation.md\\), above --max-time 60 s; use fewer --battery-levels, or raise --max-time"
  LINES 0
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --battery-levels 100000 --max-time 60)
rdv_cli_case(max_time_evaluate 1 ERR "solve too long: 100000 battery levels .* above --max-time 90 s"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --battery-levels 100000 --max-time 90)
rdv_cli_case(max_time_sweep 1 ERR "solve too long: 100000 battery levels .* above --max-time 60 s"
  COMMAND ${RDV_PLAN} sweep --scenario ${SC}/toy.json --battery-levels 100000 --deltas 0.1 --max-time 60 --out ${WORK}/sweep_max_time)
# Under the limit the solve runs as without it: stdout as always, stderr empty (an estimate of
# about a second is not announced; no progress without a terminal).
rdv_cli_case(max_time_under 0 ERR "^$" OUT "status          optimal" LINES 12
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --battery-levels 3001 --max-time 600)
rdv_cli_case(max_time_nan 2 ERR "--max-time: must be a finite number, got nan"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --max-time nan)
rdv_cli_case(max_time_below_1s 2 ERR "--max-time: must be 0 or in \\[1, 1e\\+09\\] s, got 0.5"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --max-time 0.5)
rdv_cli_case(trials_2e9 1 ERR "--trials 2000000000 needs about .* GiB for its results, above --max-memory .*; use fewer trials"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --trials 2000000000 --max-memory 4G)
rdv_cli_case(convergence_1e9 1 ERR "--convergence 1000000000 needs about .* GiB for its results, above --max-memory"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --convergence 1000,1000000000 --max-memory 4G)
rdv_cli_case(convergence_not_a_count 2 ERR "--convergence: \"1e9\" is not a trial count in \\[1, 2147483647\\]"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --convergence 1e9)
rdv_cli_case(max_memory_bad 2 ERR "--max-memory: unknown unit \"X\""
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --max-memory 12X)
rdv_cli_case(sweep_steps_1e12 2 ERR "--deltas 0:1:1e-12 gives 1e\\+12 points, more than 1000; use a larger step"
  COMMAND ${RDV_PLAN} sweep --scenario ${SC}/toy.json --deltas 0:1:1e-12)

# ---- delta at the edges: a policy of risk <= delta as computed, or exit 3 with the smallest
# achievable risk, the same number in the summary and the message.
rdv_cli_case(toy_delta_0_infeasible 3
  OUT "smallest achievable 4.477[0-9]*e-11" ERR "infeasible: delta = 0 is below the smallest achievable risk 4.477[0-9]*e-11"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --delta 0 --out ${WORK}/never.json)

rdv_cli_case(validate_missing_file 1 ERR "no_such_file.json: cannot open scenario file"
  COMMAND ${RDV_PLAN} validate --scenario ${SC}/no_such_file.json)

# ---- Bad command lines: exit 2 with CLI11's (or our) one-line message.
rdv_cli_case(unknown_option 2 ERR "The following argument was not expected: --no-such-option"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --no-such-option)
rdv_cli_case(missing_subcommand 2 ERR "A subcommand is required" COMMAND ${RDV_PLAN})
rdv_cli_case(missing_required 2 ERR "--scenario is required" COMMAND ${RDV_PLAN} solve)
rdv_cli_case(delta_nan 2 ERR "--delta: must be a finite number, got nan"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --delta nan)
rdv_cli_case(delta_inf 2 ERR "--delta: must be a finite number, got inf"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --delta inf)
rdv_cli_case(delta_1.5 2 ERR "--delta: must be in \\[0, 1\\], got 1.5"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --delta 1.5)
rdv_cli_case(battery_levels_1e400 2 ERR "--battery-levels"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --battery-levels 1e400)
rdv_cli_case(trial_minus_1 2 ERR "--trial: must be an integer in \\[0, 9223372036854775807\\], got -1"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --trial -1)
rdv_cli_case(seed_minus_1 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\], got -1"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --seed -1)
# Integers are decimal digits in their stated range: no wrap, no saturation, no hex, no '+'.
rdv_cli_case(seed_2_pow_64 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\], got 18446744073709551616"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --seed 18446744073709551616)
rdv_cli_case(seed_huge 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\], got 99999999999999999999999"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --seed 99999999999999999999999)
rdv_cli_case(seed_2_pow_63 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\], got 9223372036854775808"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --seed 9223372036854775808)
rdv_cli_case(seed_hex 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\] in decimal digits, got \"0x10\""
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --seed 0x10)
rdv_cli_case(seed_plus 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\] in decimal digits, got \"\\+5\""
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --seed +5)
rdv_cli_case(seed_max 0 OUT "seed 9223372036854775807"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --seed 9223372036854775807)
# Output paths are checked before anything runs: one line naming the path and why, exit 2.
rdv_cli_case(render_out_missing_folder 2 ERR "--out: cannot write /nonexistent/dir/x: folder /nonexistent/dir does not exist"
  COMMAND ${RDV_PLAN} render --scenario ${SC}/toy.json --out /nonexistent/dir/x)
rdv_cli_case(sweep_out_proc 2 ERR "--out: cannot write /proc/x: folder /proc does not take new files"
  COMMAND ${RDV_PLAN} sweep --scenario ${SC}/toy.json --out /proc/x)
rdv_cli_case(solve_out_missing_folder 2 ERR "--out: cannot write /nonexistent/p.json: folder /nonexistent does not exist"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --out /nonexistent/p.json)
rdv_cli_case(evaluate_paper_results_missing 2 ERR "--paper-results: File does not exist: /nonexistent.json"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --paper-results /nonexistent.json)
rdv_cli_case(trials_0 2 ERR "--trials: must be an integer in \\[1, 2147483647\\], got 0"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --trials 0)
rdv_cli_case(ugv_resolution_nan 2 ERR "--ugv-resolution: must be a finite number, got nan"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --ugv-resolution nan)
rdv_cli_case(policy_and_delta 2 ERR "give either --policy or --delta/--greedy, not both"
  COMMAND ${RDV_PLAN} simulate --policy ${WORK}/toy_policy.json --delta 0.1 FIXTURE toy_policy)
rdv_cli_case(help 0 OUT "Usage:" COMMAND ${RDV_PLAN} solve --help)

# ---- decide: every line answered, the stream goes on to the end of input (exit 0).
add_test(NAME cli.input.fixture_toy_policy
         COMMAND ${RDV_PLAN} solve --scenario ${SC}/toy.json --out ${WORK}/toy_policy.json)
set_tests_properties(cli.input.fixture_toy_policy PROPERTIES LABELS unit FIXTURES_SETUP toy_policy)
set(POLICY ${WORK}/toy_policy.json)
rdv_cli_case(decide_ok 0 LINES 1 STDIN ${CASES}/decide_ok.jsonl OUT "\"action\":\"" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_energy_1e400 0 LINES 1 STDIN ${CASES}/decide_energy_1e400.jsonl
  OUT "\"error\":\"line 1: number out of range: .*1e400" FIXTURE toy_policy COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_invalid_utf8 0 LINES 1 STDIN ${CASES}/decide_invalid_utf8.jsonl
  OUT "\"error\":\"line 1: invalid JSON: .*invalid string: ill-formed UTF-8" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_k_2p32plus1 0 LINES 1 STDIN ${CASES}/decide_k_2p32plus1.jsonl
  OUT "\"error\":\"line 1: k = 4294967297 is outside \\[0, 3\\]\"" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_k_2p31 0 LINES 1 STDIN ${CASES}/decide_k_2p31.jsonl
  OUT "\"error\":\"line 1: k = 2147483648 is outside \\[0, 3\\]\"" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_heading_2p32plus1 0 LINES 1 STDIN ${CASES}/decide_heading_2p32plus1.jsonl
  OUT "\"error\":\"line 1: ugv.heading_task = 4294967297 is outside \\[0, 1\\]\"" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_energy_negative 0 LINES 1 STDIN ${CASES}/decide_energy_negative.jsonl
  OUT "\"error\":\"line 1: energy_j = -1.0 J is outside \\[0, 60000.0\\] J \\(a measured energy cannot be negative or above the battery's capacity\\)\""
  FIXTURE toy_policy COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_energy_above_battery 0 LINES 1 STDIN ${CASES}/decide_energy_above_battery.jsonl
  OUT "\"error\":\"line 1: energy_j = 60000.5 J is outside \\[0, 60000.0\\] J" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_no_road 0 LINES 1 STDIN ${CASES}/decide_no_road.jsonl
  OUT "\"error\":\"line 1: ugv.edge: no road joins \\\\\"n0\\\\\" and \\\\\"n3\\\\\"\"" FIXTURE toy_policy
  COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_offset_beyond_edge 0 LINES 1 STDIN ${CASES}/decide_offset_beyond_edge.jsonl
  OUT "\"error\":\"line 1: ugv.offset_m = 5000 is outside \\[0, 1000.0\\] m, the length of road \\\\\"n0\\\\\"-\\\\\"n1\\\\\"\""
  FIXTURE toy_policy COMMAND ${RDV_PLAN} decide --policy ${POLICY})
rdv_cli_case(decide_all_lines_answered 0 LINES 10 STDIN ${CASES}/decide_all.jsonl OUT "\n\\{\"action\":\"[a-z_]+\"[^\n]*\n$"
  FIXTURE toy_policy COMMAND ${RDV_PLAN} decide --policy ${POLICY})

# ---- Process options of the DDS programs: finite and in range, exit 2 before any DDS set-up.
if(RDV_BUILD_DDS)
  set(PLANNER $<TARGET_FILE:rdv_planner>)
  set(UAV $<TARGET_FILE:rdv_uav_agent>)
  set(UGV $<TARGET_FILE:rdv_ugv_agent>)
  rdv_cli_case(planner_time_scale_nan 2 ERR "--time-scale: must be a finite number, got nan"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --time-scale nan)
  rdv_cli_case(planner_time_scale_1e-9 2 ERR "--time-scale: must be 0 or in \\[0.001, 1000\\], got 1e-9"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --time-scale 1e-9)
  rdv_cli_case(planner_timeout_1e300 2 ERR "--timeout: must be 0 or in \\[0.001, 604800\\] s, got 1e300"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --timeout 1e300)
  rdv_cli_case(planner_timeout_nan 2 ERR "--timeout: must be a finite number, got nan"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --timeout nan)
  rdv_cli_case(planner_timeout_negative 2 ERR "--timeout: must be 0 or in \\[0.001, 604800\\] s, got -1"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --timeout -1)
  rdv_cli_case(planner_lease_1e-9 2 ERR "--lease: must be in \\[0.1, 3600\\] s, got 1e-9"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --lease 1e-9)
  rdv_cli_case(planner_unknown_option 2 ERR "The following argument was not expected: --bogus"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --bogus)
  rdv_cli_case(uav_planner_wait_1e300 2 ERR "--planner-wait: must be in \\[0.001, 604800\\], got 1e300"
    COMMAND ${UAV} --scenario ${SC}/toy.json --planner-wait 1e300)
  rdv_cli_case(uav_planner_wait_nan 2 ERR "--planner-wait: must be a finite number, got nan"
    COMMAND ${UAV} --scenario ${SC}/toy.json --planner-wait nan)
  rdv_cli_case(uav_lease_inf 2 ERR "--lease: must be a finite number, got inf"
    COMMAND ${UAV} --scenario ${SC}/toy.json --lease inf)
  rdv_cli_case(uav_request_below_nan 2 ERR "--request-rendezvous-below: must be a finite number, got nan"
    COMMAND ${UAV} --scenario ${SC}/toy.json --request-rendezvous-below nan)
  rdv_cli_case(uav_charger_wait_0 2 ERR "--charger-wait: must be in \\[0.001, 604800\\], got 0"
    COMMAND ${UAV} --scenario ${SC}/toy.json --charger-wait 0)
  rdv_cli_case(uav_charger_wait_nan 2 ERR "--charger-wait: must be a finite number, got nan"
    COMMAND ${UAV} --scenario ${SC}/toy.json --charger-wait nan)
  rdv_cli_case(ugv_planner_wait_minus_inf 2 ERR "--planner-wait: must be a finite number, got -inf"
    COMMAND ${UGV} --scenario ${SC}/toy.json --planner-wait -inf)
  rdv_cli_case(ugv_missing_scenario 2 ERR "--scenario is required" COMMAND ${UGV})
  # Team and vehicle ids: 1 to 64 of A-Z a-z 0-9 _ . -, checked on the command line (exit 2).
  string(REPEAT "a" 250 long_team)
  rdv_cli_case(planner_team_too_long 2 ERR "--team: must be 1 to 64 characters, got 250"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --team ${long_team})
  rdv_cli_case(uav_team_not_ascii 2 ERR "--team: may hold only A-Z a-z 0-9 _ . - \\(got byte 0xE2\\)"
    COMMAND ${UAV} --scenario ${SC}/toy.json --team t€)
  rdv_cli_case(ugv_id_slash 2 ERR "--ugv-id: may hold only A-Z a-z 0-9 _ . - \\(got \"/\"\\)"
    COMMAND ${UGV} --scenario ${SC}/toy.json --ugv-id a/b)
  rdv_cli_case(planner_seed_hex 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\] in decimal digits, got \"0x10\""
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --seed 0x10)
  rdv_cli_case(planner_seed_2_pow_64 2 ERR "--seed: must be an integer in \\[0, 9223372036854775807\\], got 18446744073709551616"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --seed 18446744073709551616)
  rdv_cli_case(uav_domain_hex 2 ERR "--domain: must be an integer in \\[0, 232\\] in decimal digits, got \"0x10\""
    COMMAND ${UAV} --scenario ${SC}/toy.json --domain 0x10)
  # Output folders are checked before anything starts (one line, exit 2).
  rdv_cli_case(planner_out_proc 2 ERR "--out: cannot write into /proc/x: folder /proc does not take new files"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --out /proc/x)
  rdv_cli_case(ugv_state_dir_proc 2 ERR "--state-dir: cannot write into /proc/nope: folder /proc does not take new files"
    COMMAND ${UGV} --scenario ${SC}/toy.json --state-dir /proc/nope)
  rdv_cli_case(uav_state_dir_missing_parent 2 ERR "--state-dir: cannot write into /nonexistent/a/b: folder /nonexistent/a does not exist"
    COMMAND ${UAV} --scenario ${SC}/toy.json --state-dir /nonexistent/a/b)
  # --disturbance: one parser (common/disturbance.hpp) in every program; a bad spec names its field.
  rdv_cli_case(uav_disturbance_bad_field 2 ERR "disturbance \"extra_task:x:0:0\": K \\(tour node the UAV leaves\\) must be an integer"
    COMMAND ${UAV} --scenario ${SC}/toy.json --disturbance extra_task:x:0:0)
  rdv_cli_case(ugv_disturbance_twice 2 ERR "disturbance \"ugv_speed:0.8\": ugv_speed is given twice"
    COMMAND ${UGV} --scenario ${SC}/toy.json --disturbance ugv_speed:0.9 --disturbance ugv_speed:0.8)
  # A fleet's processes (docs/distributed.md, "Fleets"): what they refuse, one line, exit 1.
  rdv_cli_case(planner_fleet_policy_refused 1 ERR "rdv_planner: error: --policy: a fleet is planned jointly by rdv_planner itself. give no --policy"
    COMMAND ${PLANNER} --scenario ${SC}/isr_fleet_3x2.json --policy ${SC}/toy.json)
  rdv_cli_case(planner_fleet_ids_refused 1 ERR "rdv_planner: error: --uav-id, --ugv-id: a fleet.s vehicles are named by its scenario"
    COMMAND ${PLANNER} --scenario ${SC}/isr_fleet_3x2.json --uav-id uav2)
  rdv_cli_case(uav_fleet_unknown_id 1 ERR "rdv_uav_agent: error: --uav-id uav9: not a UAV of fleet isr_fleet_3x2 \\(uav1, uav2, uav3\\)"
    COMMAND ${UAV} --scenario ${SC}/isr_fleet_3x2.json --uav-id uav9)
  rdv_cli_case(ugv_fleet_unknown_id 1 ERR "rdv_ugv_agent: error: --ugv-id ugv7: not a UGV of fleet isr_fleet_3x2 \\(ugv1, ugv2\\)"
    COMMAND ${UGV} --scenario ${SC}/isr_fleet_3x2.json --ugv-id ugv7)
  # A restart (--out with a mission log) in another naming or on another domain than the log's is
  # refused: the vehicles still flying it would never be reached. The logs are copied: nothing is
  # written to the source tree.
  file(COPY ${CASES}/log_ros2_domain211 ${CASES}/log_native_domain212 ${CASES}/log_announced_task ${CASES}/log_finished
       ${CASES}/log_secure_domain215 ${CASES}/log_learning_domain216 DESTINATION ${WORK})
  rdv_cli_case(planner_restart_other_naming 1 ERR "was flown on DDS domain 211 in ros2 naming, this planner runs on domain 211 in native naming: restart it with --domain 211 --ros2"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 211 --out ${WORK}/log_ros2_domain211)
  rdv_cli_case(planner_restart_other_domain 1 ERR "was flown on DDS domain 212 in native naming, this planner runs on domain 0 in native naming: restart it with --domain 212 without --ros2"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --out ${WORK}/log_native_domain212)
  # Every option that makes the mission is compared with the log's: one line naming both values.
  rdv_cli_case(planner_restart_other_time_scale 1 ERR "log_native_domain212/mission_log.jsonl was flown with --time-scale 0, this planner has --time-scale 50: restart it with --time-scale 0"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 212 --team team1 --time-scale 50 --out ${WORK}/log_native_domain212)
  rdv_cli_case(planner_restart_other_seed 1 ERR "was flown with --seed 1, this planner has --seed 2: restart it with --seed 1"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 212 --team team1 --seed 2 --out ${WORK}/log_native_domain212)
  rdv_cli_case(planner_restart_other_team 1 ERR "was flown with --team team1, this planner has --team t9: restart it with --team team1, or use another --out"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 212 --team t9 --out ${WORK}/log_native_domain212)
  rdv_cli_case(planner_restart_other_scenario 1 ERR "was flown with scenario \"toy\" \\(hash aa89d1d3a0be807a\\), this planner has scenario \"isr_paper_short\" \\(hash [0-9a-f]+\\): restart it with the log.s scenario file, or use another --out"
    COMMAND ${PLANNER} --scenario ${SC}/isr_paper_short.json --domain 212 --team team1 --out ${WORK}/log_native_domain212)
  rdv_cli_case(planner_restart_other_decider 1 ERR "log_learning_domain216/mission_log.jsonl was flown with decision options --replan on --replan-every 0 --learn-energy on, this planner has decision options --replan on --replan-every 0 --learn-energy off: restart it with --replan on --replan-every 0 --learn-energy on"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 216 --team team1 --out ${WORK}/log_learning_domain216)
  rdv_cli_case(planner_restart_other_security 1 ERR "log_secure_domain215/mission_log.jsonl was flown with DDS-Security on, this planner has DDS-Security off: restart it with --security DIR \\(the mission.s credentials\\)"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 215 --team team1 --out ${WORK}/log_secure_domain215)
  # A finished mission (its outcome logged, its summary written) is not flown again: nothing is written.
  rdv_cli_case(planner_restart_finished 1 ERR "log_finished/mission_log.jsonl holds a finished mission \\(outcome completed, summary in .*log_finished/summary.json\\): nothing to resume. use another --out to fly it again"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 214 --team team1 --out ${WORK}/log_finished)
  # With other announced task points (new_task) than the log's: its replay would replan otherwise.
  # A log written before the announcement record named them announced none.
  rdv_cli_case(planner_restart_other_tasks 1 ERR "the mission log .*log_announced_task/mission_log.jsonl was flown with the announced task points new_task:1:2250:2000, this planner is told of new_task:2:100:200: its replay would decide otherwise; restart it with --disturbance new_task:1:2250:2000"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 213 --out ${WORK}/log_announced_task --disturbance new_task:2:100:200)
  rdv_cli_case(planner_restart_without_tasks 1 ERR "was flown with the announced task points new_task:1:2250:2000, this planner is told of none: .* restart it with --disturbance new_task:1:2250:2000"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 213 --out ${WORK}/log_announced_task)
  rdv_cli_case(planner_restart_old_log_with_task 1 ERR "log_native_domain212/mission_log.jsonl was flown with the announced task points none, this planner is told of new_task:1:2250:2000: .* restart it without --disturbance new_task"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --domain 212 --out ${WORK}/log_native_domain212 --disturbance new_task:1:2250:2000)
  # Against the scenario, once it is loaded (before any DDS entity): exit 1 like a bad scenario.
  rdv_cli_case(uav_disturbance_outside_tour 1 ERR "K \\(tour node the UAV leaves\\) must be in \\[0, 3\\] for scenario \"toy\", got 4"
    COMMAND ${UAV} --scenario ${SC}/toy.json --disturbance extra_task:4:0:0)
  # The planner process takes the same option (it applies the announced task points, new_task).
  rdv_cli_case(planner_disturbance_bad_field 2 ERR "disturbance \"new_task:1:0\": expected new_task:K:X:Y"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --disturbance new_task:1:0)
  rdv_cli_case(planner_disturbance_twice 2 ERR "disturbance \"ugv_speed:1\": ugv_speed is given twice"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --disturbance ugv_speed:1 --disturbance ugv_speed:1)
  rdv_cli_case(planner_disturbance_outside_tour 1 ERR "disturbance \"new_task:4:0:0\": K \\(tour node the UAV leaves\\) must be in \\[0, 3\\] for scenario \"toy\", got 4"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --disturbance new_task:4:0:0)
  # --discovery-server HOST:PORT[,HOST:PORT...] (docs/distributed.md, "Discovery Server"): a malformed value
  # is one line naming the option and the entry, exit 2; a server off loopback with the loopback
  # transport one line, exit 1, before anything starts.
  rdv_cli_case(uav_discovery_server_no_port 2 ERR "--discovery-server: entry 0 \"127.0.0.1\" has no :PORT \\(expected HOST:PORT\\[,HOST:PORT...\\]"
    COMMAND ${UAV} --scenario ${SC}/toy.json --discovery-server 127.0.0.1)
  rdv_cli_case(planner_discovery_server_port_70000 2 ERR "--discovery-server: entry 0 \"127.0.0.1:70000\": the port must be an integer in \\[1, 65535\\], got \"70000\""
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --discovery-server 127.0.0.1:70000)
  rdv_cli_case(ugv_discovery_server_port_0 2 ERR "--discovery-server: entry 0 \"127.0.0.1:0\": the port must be an integer in \\[1, 65535\\], got \"0\""
    COMMAND ${UGV} --scenario ${SC}/toy.json --discovery-server 127.0.0.1:0)
  rdv_cli_case(ugv_discovery_server_empty_entry 2 ERR "--discovery-server: entry 1 is empty"
    COMMAND ${UGV} --scenario ${SC}/toy.json --discovery-server 127.0.0.1:11811,)
  rdv_cli_case(planner_discovery_server_comma 2 ERR "--discovery-server: entry 0 is empty"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --discovery-server ,)
  rdv_cli_case(uav_discovery_server_bad_host 2 ERR "--discovery-server: entry 0 \"300.1.2.3:11811\": \"300.1.2.3\" is not an IPv4 address or a host name that resolves to one"
    COMMAND ${UAV} --scenario ${SC}/toy.json --discovery-server 300.1.2.3:11811)
  rdv_cli_case(uav_discovery_server_no_host 2 ERR "--discovery-server: entry 0 \":11811\" has no host"
    COMMAND ${UAV} --scenario ${SC}/toy.json --discovery-server :11811)
  rdv_cli_case(planner_discovery_server_twice 2 ERR "--discovery-server: entry 1 \"localhost:11811\" is given twice"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --discovery-server 127.0.0.1:11811,localhost:11811)
  rdv_cli_case(ugv_discovery_server_off_loopback 1 ERR "rdv_ugv_agent: error: --discovery-server 10.1.2.3:11811: server 10.1.2.3:11811 is not on 127.0.0.0/8, and the udp transport talks on 127.0.0.1 only: for a server on another host use --dds-profile FILE \\(or --transport builtin\\)"
    COMMAND ${UGV} --scenario ${SC}/toy.json --discovery-server 10.1.2.3:11811)
  rdv_cli_case(uav_discovery_server_with_security 1 ERR "rdv_uav_agent: error: --discovery-server cannot be combined with --security: Fast DDS 2.9 has no secure Discovery Server"
    COMMAND ${UAV} --scenario ${SC}/toy.json --discovery-server 127.0.0.1:11811 --security ${SC})
  rdv_cli_case(planner_max_initial_peers_0 2 ERR "--max-initial-peers: must be an integer in \\[1, 120\\], got 0"
    COMMAND ${PLANNER} --scenario ${SC}/toy.json --max-initial-peers 0)
endif()

# ---- Fleet scenarios (docs/scenario.md, "Fleets"; docs/evaluation.md, "Fleets: independent pairs").
rdv_cli_case(fleet_validate_isr_3x2 0 LINES 6
  OUT "isr_fleet_3x2.json: valid fleet scenario \"isr_fleet_3x2\" \\(hash 51a3f13973bcfe3b\\): 34 road nodes, 33 road edges, 3 UAVs, 2 UGVs\n  UAV uav1 +7 legs \\(25849.4 m\\).*UAV uav2 +7 legs \\(34538.0 m\\).*UAV uav3 +7 legs \\(45156.9 m\\).*UGV ugv1 +3 task nodes \\(r16 -> r14 -> r32\\), start r16, 4.5 m/s, 1 charger\n  UGV ugv2 +2 task nodes \\(r32 -> r14\\), start r32"
  COMMAND ${RDV_PLAN} validate --scenario ${SC}/isr_fleet_3x2.json)
rdv_cli_case(fleet_validate_8x3 0 LINES 12
  OUT "fleet_8x3.json: valid fleet scenario \"fleet_8x3\" \\(hash [0-9a-f]+\\): 42 road nodes, 71 road edges, 8 UAVs, 3 UGVs\n  UAV uav1 .*UAV uav8 +7 legs.*UGV ugv3 +4 task nodes \\(g1_4 -> g1_6 -> g4_6 -> g4_4\\)"
  COMMAND ${RDV_PLAN} validate --scenario ${SC}/fleet_8x3.json)
rdv_cli_case(fleet_both_forms 1 ERR "toy_fleet_both_forms.json: \\(root\\): holds both the single form \\(\"uav\", \"ugv\"\\) and the fleet form \\(\"uavs\", \"ugvs\"\\): a scenario lists one UAV and one UGV, or a fleet, not both"
  COMMAND ${RDV_PLAN} validate --scenario ${CASES}/toy_fleet_both_forms.json)
rdv_cli_case(fleet_solve_refused 1 ERR "isr_fleet_3x2.json: \\(root\\): a fleet of 3 UAVs and 2 UGVs \\(\"uavs\", \"ugvs\"\\), where one UAV and one UGV \\(\"uav\", \"ugv\"\\) are read: this command takes one pair. fleets are read by rdv_plan validate, simulate, evaluate, compare, sweep and render, by rdv_planner and by the agents"
  COMMAND ${RDV_PLAN} solve --scenario ${SC}/isr_fleet_3x2.json)
rdv_cli_case(fleet_evaluate_json 0 LINES 1
  OUT "^\\{.*\"baseline\":\"independent_pairs\",.*\"delta\":0\\.2,.*\"joint_failure_rate_ci95\":\\[0\\.1199[0-9]+,0\\.2226[0-9]+\\],\"joint_failures\":33,.*\"pair_delta\":0\\.1,.*\"total_wall_s\":[0-9.e-]+,\"trials\":200,\"uavs\":.\\{.*\"uav\":\"uav1\",\"uav_delta\":0\\.1,\"ugv\":\"ugv1\".*\"uav\":\"uav2\",\"uav_delta\":0\\.1,\"ugv\":\"ugv1\".*\"ugvs\":.\\{\"avg_rendezvous\":[0-9.]+,\"shared\":true,\"uavs\":.\"uav1\",\"uav2\".,\"ugv\":\"ugv1\"\\}.\\}\n$"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --json --fleet-planner independent)
rdv_cli_case(fleet_evaluate_text 0
  OUT "each pair solved for delta / 2 = 0\\.1, blind to the other UAVs\n  ugv1     serves uav1, uav2: several UAVs count on this UGV.*Joint failure rate \\(any UAV failed\\) +0\\.16500 \\[0\\.11997, 0\\.22266\\] \\(33 of 200 trials\\)  delta 0\\.2\n"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --fleet-planner independent --fleet-coupling none)
rdv_cli_case(fleet_evaluate_isr_3x2 0 LINES 1 TIMEOUT 120
  OUT "\"fleet\":\"isr_fleet_3x2\",.*\"meets_delta\":true,.*\"pair_delta\":0\\.0333333"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/isr_fleet_3x2.json --delta 0.1 --trials 300 --json --fleet-planner independent)
rdv_cli_case(fleet_evaluate_infeasible 3 ERR "uav1 \\(with ugv1\\): infeasible: delta = 0 is below the smallest achievable risk"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0 --trials 20 --fleet-planner independent)
rdv_cli_case(fleet_evaluate_policy 2 ERR "--policy: a fleet needs one policy per UAV"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --policy ${CASES}/none.json)
rdv_cli_case(fleet_evaluate_disturbance 2 ERR "--disturbance: a fleet names the vehicle a disturbance is of: --fleet-disturbance VEHICLE=SPEC"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --disturbance ugv_speed:0.5)
# --fleet-disturbance VEHICLE=SPEC: a UGV's stop flown by every UAV bound to it; one line, exit 2, on a bad one.
rdv_cli_case(fleet_disturbance_ok 0 LINES 1 OUT "\"disturbances\":\\{\"ugv1\":.\"ugv_stop:300:600\".\\}"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 50 --json --fleet-disturbance ugv1=ugv_stop:300:600)
rdv_cli_case(fleet_disturbance_text 0 OUT "disturbances ugv1 ugv_stop:300:600 \\(flown by the UAVs they concern"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 50 --fleet-planner independent --fleet-disturbance ugv1=ugv_stop:300:600)
rdv_cli_case(fleet_disturbance_unknown_vehicle 2 ERR "--fleet-disturbance: \"ugv9=ugv_stop:300:600\": no vehicle \"ugv9\" in fleet \"toy_fleet_2x1\""
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-disturbance ugv9=ugv_stop:300:600)
rdv_cli_case(fleet_disturbance_wrong_kind 2 ERR "--fleet-disturbance: \"ugv1=uav_energy_bias:1.1\": ugv1 is a UGV; \"uav_energy_bias:1.1\" disturbs a UAV"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-disturbance ugv1=uav_energy_bias:1.1)
rdv_cli_case(fleet_disturbance_no_vehicle 2 ERR "--fleet-disturbance: \"ugv_stop:300:600\": expected VEHICLE=SPEC, e.g. ugv1=ugv_stop:300:600"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-disturbance ugv_stop:300:600)
rdv_cli_case(fleet_disturbance_outside_tour 2 ERR "--fleet-disturbance: disturbance \"extra_task:9:0:0\": K \\(tour node the UAV leaves\\) must be in \\[0, 3\\]"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-disturbance uav2=extra_task:9:0:0)
rdv_cli_case(fleet_disturbance_single_pair 2 ERR "--fleet-disturbance: the scenario is not a fleet"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --fleet-disturbance ugv1=ugv_stop:300:600)
# The coupled evaluation (the default: every UAV against the same UGVs, docs/simulation.md
# "Fleets: the coupled trial") and the uncoupled one (--fleet-coupling none). On the toy's two
# pairs sharing ugv1 the waits cost time, not energy: the same 33 joint failures.
rdv_cli_case(fleet_coupled_text 0
  OUT "200 trials, coupled \\(the UAVs share the UGVs and their chargers\\)\n.*  ugv1     serves uav1, uav2: several UAVs share this UGV \\(flown coupled.*Joint failure rate \\(any UAV failed\\) +0\\.16500 \\[0\\.11997, 0\\.22266\\] \\(33 of 200 trials\\).*UGV conflicts \\(ordered while committed\\) +1\\.345 per trial \\(176 of 200 trials with one\\)\nCharger waits \\(every charger busy\\) +0\\.925 per trial, 243\\.5 s per trial\nWaits past the meeting time +399\\.6 s per trial\n"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --fleet-planner independent)
rdv_cli_case(fleet_coupled_json 0 LINES 1
  OUT "\"coupling\":\"shared\",.*\"shared_ugvs\":\\{\"charger_wait_s_per_trial\":243\\.45[0-9]+,\"charger_waits_per_trial\":0\\.925,\"conflicts_per_trial\":1\\.345,\"late_wait_s_per_trial\":399\\.61[0-9]+,\"trials_with_conflict\":176\\}"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --json)
rdv_cli_case(fleet_coupling_none_json 0 LINES 1 OUT "\"coupling\":\"none\",\"decider\""
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 50 --seed 1 --json --fleet-coupling none)
rdv_cli_case(fleet_coupling_none_text 0 OUT "uncoupled \\(each UAV its own copy of its UGV\\).*Coupling +none: each UAV flew its own copy of its UGV \\(--fleet-coupling none\\)"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 50 --seed 1 --fleet-coupling none)
rdv_cli_case(fleet_coupling_bad 2 ERR "--fleet-coupling: maybe not in \\{shared,none\\}"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-coupling maybe)
rdv_cli_case(fleet_coupling_single_pair 2 ERR "--fleet-coupling: the scenario is not a fleet"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --fleet-coupling none)
# The joint planner's conflict rule (docs/solver.md "Fleets: the conflict rule"): the toy's one UGV
# serves both UAVs, whose windows overlap; no other binding exists, the plan is kept and marked.
rdv_cli_case(fleet_conflicts_text 0
  OUT "conflict rule disjoint_windows: no binding tried is free of overlapping windows: the best plan is kept \\(no bound claimed under coupling\\) \\(1 plan certified\\)"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 20 --seed 1)
rdv_cli_case(fleet_conflicts_ignore_json 0 LINES 1
  OUT "\"balanced_fallback\":false,.*\"conflict_free\":false,\"conflict_plans\":1,\"conflict_rule\":\"ignore\""
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 20 --seed 1 --json --fleet-conflicts ignore)
rdv_cli_case(fleet_conflicts_independent 2 ERR "--fleet-conflicts: the independent-pairs baseline has no conflict rule \\(give --fleet-planner joint\\)"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-planner independent --fleet-conflicts ignore)
# The joint planner (the default on a fleet; docs/solver.md "Fleets: joint risk allocation",
# docs/evaluation.md "Fleets: the joint planner"). Two identical pairs: delta / 2 each, the
# baseline's policies and trials exactly (33 joint failures in both).
rdv_cli_case(fleet_joint_json 0 LINES 1
  OUT "^\\{\"allocation\":\\{\"balanced_fallback\":false,\"binding\":\"search\",.*\"delta_sum\":0\\.2,.*\"search\":\"exhaustive\",.*\"status\":\"constrained\"\\},.*\"binding\":\"searched\",.*\"joint_failures\":33,.*\"planner\":\"joint\",.*\"uav_delta\":0\\.1,.*\"uav_delta\":0\\.1,"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --json)
rdv_cli_case(fleet_joint_text 0
  OUT "joint planner: one common multiplier lambda\\* = [0-9.]+ over the 2 UAVs' Lagrangians \\(constrained\\), sum of delta_i = 0\\.2 <= delta 0\\.2\n  binding searched \\(exhaustive\\).*Joint failure rate \\(any UAV failed\\) +0\\.16500 \\[0\\.11997, 0\\.22266\\] \\(33 of 200 trials\\)  delta 0\\.2\n"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --fleet-planner joint)
rdv_cli_case(fleet_joint_isr_3x2 0 LINES 1 TIMEOUT 120
  OUT "\"allocation\":\\{.*\"bindings\":8,.*\"search\":\"exhaustive\",.*\"fleet\":\"isr_fleet_3x2\",.*\"meets_delta\":true,.*\"planner\":\"joint\""
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/isr_fleet_3x2.json --delta 0.1 --trials 300 --json)
rdv_cli_case(fleet_joint_round_robin 0
  OUT "binding round robin \\(UAV i -> UGV i mod 2\\), fixed\n.*ugv1     serves uav1, uav3"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/isr_fleet_3x2.json --delta 0.1 --trials 100 --fleet-binding round_robin)
rdv_cli_case(fleet_joint_infeasible 3 ERR "rdv_plan: infeasible: delta = 0 is below the fleet's smallest achievable joint risk [0-9.e-]+ \\(the sum of the UAVs. smallest risks: uav1 [0-9.e-]+ with ugv1, uav2 [0-9.e-]+ with ugv1\\)"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --delta 0 --trials 20)
rdv_cli_case(fleet_binding_independent 2 ERR "--fleet-binding: the independent-pairs baseline binds round robin \\(give --fleet-planner joint\\)"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-planner independent --fleet-binding search)
rdv_cli_case(fleet_planner_single_pair 2 ERR "--fleet-planner: the scenario is not a fleet"
  COMMAND ${RDV_PLAN} evaluate --scenario ${SC}/toy.json --fleet-planner joint)
rdv_cli_case(fleet_planner_bad 2 ERR "--fleet-planner: maybe not in \\{joint,independent\\}"
  COMMAND ${RDV_PLAN} evaluate --scenario ${CASES}/toy_fleet_2x1.json --fleet-planner maybe)
# simulate, compare, sweep and render on a fleet (docs/evaluation.md, "Fleets: simulate, compare,
# sweep, render"): the joint planner's plan as evaluate makes it, then one coupled trial with every
# UAV's events (simulate, render), both planners side by side (compare) or the planner at every
# delta (sweep). On the toy's two UAVs sharing ugv1 at delta 0.2 (each delta_i = 0.1).
rdv_cli_case(fleet_simulate_text 0
  OUT "trial 0, coupled \\(the UAVs share the UGVs and their chargers\\)\njoint planner: one common multiplier.*ugv1     serves uav1, uav2: several UAVs share this UGV.*\n\nuav1 with ugv1, delta_i 0\\.1\nk=0 .*outcome completed: time 1588\\.2 s, distance 10827\\.1 m, 2 rendezvous\ndecisions 4, off-model 0, replans 2 \\(0 infeasible\\)\n\nuav2 with ugv1, delta_i 0\\.1\nk=0 .*\n\nRendezvous with ugv1 +3 \\(serves uav1, uav2\\)\nUGV conflicts \\(ordered while committed\\) +2\nCharger waits \\(every charger busy\\) +1, 214\\.9 s\nWaits past the meeting time +520\\.7 s\nJoint outcome +completed \\(every UAV\\)\nSum of tour times +2876\\.5 s\nMakespan \\(longest tour\\) +1588\\.2 s\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --seed 1)
rdv_cli_case(fleet_simulate_json 0 LINES 1
  OUT "^\\{\"allocation\":\\{\"balanced_fallback\":false,.*\"coupling\":\"shared\",\"decider\":\"cmdp\\(delta=0\\.1, replanning\\)\",\"delta\":0\\.2,\"disturbances\":\\{\\},\"failed_uavs\":\\[\\],\"fleet\":\"toy_fleet_2x1\",\"hash\":\"[0-9a-f]+\",\"joint_outcome\":\"completed\",\"makespan_s\":1588\\.2[0-9]*,\"plan_wall_s\":[0-9.e-]+,\"planner\":\"joint\",\"seed\":1,\"shared_ugvs\":\\{\"charger_wait_s\":214\\.8[0-9]*,\"charger_waits\":1,\"conflicts\":2,\"late_wait_s\":520\\.6[0-9]*\\},\"sum_time_s\":2876\\.4[0-9]*,\"trial\":0,\"uavs\":\\[\\{\"decisions\":4,\"delta_i\":0\\.1,\"distance_m\":10827\\.[0-9]+,\"events\":\\[\\{\"action\":\"forward_br\",.*\\}\\],.*\"rendezvous_count\":2,\"replans\":2,\"total_time_s\":1588\\.2[0-9]*,\"trial\":0,\"uav_id\":\"uav1\",\"ugv_id\":\"ugv1\"\\},\\{\"decisions\":4,.*\"uav_id\":\"uav2\",\"ugv_id\":\"ugv1\"\\}\\],\"ugvs\":\\[\\{\"rendezvous\":3,\"uavs\":\\[\"uav1\",\"uav2\"\\],\"ugv\":\"ugv1\"\\}\\]\\}\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --seed 1 --json)
rdv_cli_case(fleet_simulate_uncoupled_json 0 LINES 1
  OUT "\"coupling\":\"none\",\"decider\".*\"planner\":\"independent_pairs\",\"seed\":1,\"sum_time_s\""
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --seed 1 --json --fleet-coupling none --fleet-planner independent)
rdv_cli_case(fleet_simulate_isr_3x2 0 LINES 1 TIMEOUT 120
  OUT "\"fleet\":\"isr_fleet_3x2\",.*\"planner\":\"joint\",.*\"uavs\":\\[\\{.*\"ugv_id\":\"ugv1\"\\},.*\"ugv_id\":\"ugv2\"\\},.*\"ugv_id\":\"ugv2\"\\}\\],\"ugvs\":\\[\\{\"rendezvous\":[0-9]+,\"uavs\":\\[\"uav1\"\\],\"ugv\":\"ugv1\"\\},\\{\"rendezvous\":[0-9]+,\"uavs\":\\[\"uav2\",\"uav3\"\\],\"ugv\":\"ugv2\"\\}\\]\\}"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/isr_fleet_3x2.json --delta 0.1 --seed 1 --json)
rdv_cli_case(fleet_simulate_policy 2 ERR "^rdv_plan: error: --policy: a fleet needs one policy per UAV. simulate solves them \\(give --delta, or the scenario.s\\)\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --policy ${CASES}/none.json)
rdv_cli_case(fleet_simulate_greedy 2 ERR "^rdv_plan: error: --greedy: the greedy baseline is not available on a fleet scenario yet\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --greedy 0.5)
rdv_cli_case(fleet_simulate_disturbance 2 ERR "^rdv_plan: error: --disturbance: a fleet names the vehicle a disturbance is of: --fleet-disturbance VEHICLE=SPEC\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --disturbance ugv_speed:0.5)
rdv_cli_case(fleet_simulate_unknown_vehicle 2 ERR "^rdv_plan: error: --fleet-disturbance: \"ugv9=ugv_stop:300:600\": no vehicle \"ugv9\" in fleet \"toy_fleet_2x1\"\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --fleet-disturbance ugv9=ugv_stop:300:600)
rdv_cli_case(fleet_simulate_single_pair 2 ERR "^rdv_plan: error: --fleet-coupling: the scenario is not a fleet \\(docs/scenario.md, \"Fleets\"\\)\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${SC}/toy.json --fleet-coupling none)
rdv_cli_case(fleet_simulate_coupling_bad 2 ERR "--fleet-coupling: maybe not in \\{shared,none\\}"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --fleet-coupling maybe)
rdv_cli_case(fleet_simulate_infeasible 3 ERR "^rdv_plan: infeasible: delta = 0 is below the fleet's smallest achievable joint risk [0-9.e-]+ \\(the sum of the UAVs. smallest risks: uav1 [0-9.e-]+ with ugv1, uav2 [0-9.e-]+ with ugv1\\)\n$"
  COMMAND ${RDV_PLAN} simulate --scenario ${CASES}/toy_fleet_2x1.json --delta 0)
# compare: the joint planner against the independent-pairs baseline (two identical pairs: the same
# plans, 33 joint failures of 200 each); no greedy baseline on a fleet.
rdv_cli_case(fleet_compare_text 0
  OUT "greedy thresholds with the nearest UGV: not built for fleets.*\n== joint planner ==\njoint planner: one common multiplier.*Joint failure rate \\(any UAV failed\\) +0\\.16500 \\[0\\.11997, 0\\.22266\\] \\(33 of 200 trials\\).*\n== baseline: independent pairs ==\nbaseline independent pairs.*Joint failure rate \\(any UAV failed\\) +0\\.16500.*\nrow +delta +joint rate \\[Wilson 95 %\\].*\njoint +0\\.2 +0\\.1650 \\[0\\.1200, 0\\.2227\\] .*0\\.0750/0\\.1000 0\\.1000/0\\.1000\nindependent +0\\.2 +0\\.1650 \\[0\\.1200, 0\\.2227\\] .*\njoint vs independent pairs: sum of tour times \\+0\\.0 s \\(\\+0\\.0 %\\), makespan \\+0\\.0 s \\(\\+0\\.0 %\\), joint failure rate \\+0\\.00000. within delta: joint yes, independent yes\nwrote .*fleet_compare\\.csv\n$"
  COMMAND ${RDV_PLAN} compare --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --trials 200 --seed 1 --out ${WORK}/fleet_compare)
rdv_cli_case(fleet_compare_thresholds 2 ERR "^rdv_plan: error: --thresholds: the greedy baseline with the nearest UGV is not built for fleets \\(a UAV flies against the one UGV it is bound to\\). compare flies the joint planner and the independent pairs\n$"
  COMMAND ${RDV_PLAN} compare --scenario ${CASES}/toy_fleet_2x1.json --thresholds 0.5)
rdv_cli_case(fleet_compare_planner 2 ERR "The following arguments were not expected: joint --fleet-planner"
  COMMAND ${RDV_PLAN} compare --scenario ${CASES}/toy_fleet_2x1.json --fleet-planner joint)
rdv_cli_case(fleet_compare_single_pair 2 ERR "^rdv_plan: error: --fleet-binding: the scenario is not a fleet"
  COMMAND ${RDV_PLAN} compare --scenario ${SC}/toy.json --fleet-binding search)
# sweep: the joint planner at every delta (0: infeasible, a row that says so).
rdv_cli_case(fleet_sweep_text 0
  OUT "^fleet toy_fleet_2x1 \\(hash [0-9a-f]+\\): 2 UAVs, 1 UGV, joint planner, deltas 0 to 0\\.3 \\(3\\), seed 1, physical mode, 200 trials a delta, coupled.*\nrow +delta .*\n0 +infeasible \\(plan [0-9.]+ s\\)\n0\\.2 +0\\.2 +0\\.1650 \\[0\\.1200, 0\\.2227\\] .*\n0\\.3 +0\\.3 +0\\.[0-9]+ \\[0\\.[0-9]+, 0\\.[0-9]+\\] .*\nwrote .*fleet_sweep\\.csv"
  COMMAND ${RDV_PLAN} sweep --scenario ${CASES}/toy_fleet_2x1.json --deltas 0,0.2,0.3 --trials 200 --seed 1 --out ${WORK}/fleet_sweep)
rdv_cli_case(fleet_sweep_conflicts_independent 2 ERR "^rdv_plan: error: --fleet-conflicts: the independent-pairs baseline has no conflict rule \\(give --fleet-planner joint\\)\n$"
  COMMAND ${RDV_PLAN} sweep --scenario ${CASES}/toy_fleet_2x1.json --deltas 0.2 --fleet-planner independent --fleet-conflicts ignore)
rdv_cli_case(fleet_sweep_wrong_kind 2 ERR "^rdv_plan: error: --fleet-disturbance: \"uav1=ugv_stop:1:2\": uav1 is a UAV. \"ugv_stop:1:2\" disturbs a UGV\n$"
  COMMAND ${RDV_PLAN} sweep --scenario ${CASES}/toy_fleet_2x1.json --fleet-disturbance uav1=ugv_stop:1:2)
rdv_cli_case(fleet_sweep_single_pair 2 ERR "^rdv_plan: error: --fleet-planner: the scenario is not a fleet"
  COMMAND ${RDV_PLAN} sweep --scenario ${SC}/toy.json --fleet-planner joint)
# render: every UAV's tour and flights and every UGV's route on one map (gnuplot).
rdv_cli_case(fleet_render 0 LINES 1
  OUT "^trial 0: completed, sum of tour times 2876\\.5 s, makespan 1588\\.2 s, coupled, 2 UGV conflicts. wrote .*fleet_route\\.png\n$"
  COMMAND ${RDV_PLAN} render --scenario ${CASES}/toy_fleet_2x1.json --delta 0.2 --seed 1 --out ${WORK}/fleet_route)
rdv_cli_case(fleet_render_greedy 2 ERR "^rdv_plan: error: --greedy: the greedy baseline is not available on a fleet scenario yet\n$"
  COMMAND ${RDV_PLAN} render --scenario ${CASES}/toy_fleet_2x1.json --greedy 0.4)
rdv_cli_case(fleet_render_single_pair 2 ERR "^rdv_plan: error: --fleet-disturbance: the scenario is not a fleet"
  COMMAND ${RDV_PLAN} render --scenario ${SC}/toy.json --fleet-disturbance ugv1=ugv_stop:1:2)

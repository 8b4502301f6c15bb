# Command-line checks of rdv_plan: run as `cmake -P` with RDV_PLAN, SC and WORK set.
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(expect_run code)
  cmake_parse_arguments(A "" "STDIN;OUT;ERR;EXPECT_STDERR;EXPECT_STDOUT" "ARGS" ${ARGN})
  if(A_STDIN)
    execute_process(COMMAND ${RDV_PLAN} ${A_ARGS} INPUT_FILE ${A_STDIN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  else()
    execute_process(COMMAND ${RDV_PLAN} ${A_ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  endif()
  if(NOT rc EQUAL code)
    message(FATAL_ERROR "rdv_plan ${A_ARGS}: exit ${rc}, expected ${code}\nstdout: ${out}\nstderr: ${err}")
  endif()
  if(A_EXPECT_STDERR AND NOT err MATCHES "${A_EXPECT_STDERR}")
    message(FATAL_ERROR "rdv_plan ${A_ARGS}: stderr does not match '${A_EXPECT_STDERR}':\n${err}")
  endif()
  if(A_EXPECT_STDOUT AND NOT out MATCHES "${A_EXPECT_STDOUT}")
    message(FATAL_ERROR "rdv_plan ${A_ARGS}: stdout does not match '${A_EXPECT_STDOUT}':\n${out}")
  endif()
  set(LAST_OUT "${out}" PARENT_SCOPE)
endfunction()

# Bad scenario: one line naming the JSON path, exit 1.
file(READ ${SC}/toy.json toy)
string(REPLACE "\"n3\"\n  ]" "\"r99\"\n  ]" bad "${toy}")
string(REPLACE "\"task_nodes\": [\n   \"n0\",\n   \"n3\"\n  ]" "\"task_nodes\": [\"n0\", \"r99\"]" bad "${toy}")
file(WRITE ${WORK}/bad.json "${bad}")
expect_run(1 ARGS validate --scenario ${WORK}/bad.json EXPECT_STDERR "ugv.task_nodes\\[1\\]: unknown road node \"r99\"")

# solve --json has the documented fields; the policy file is written.
expect_run(0 ARGS solve --scenario ${SC}/toy.json --json --out ${WORK}/toy_policy.json)
foreach(key states lp_rows lp_cols lp_nonzeros expected_time_s risk expected_rendezvous status timings transitions_s lp_load_s lp_solve_s lagrangian_s total_s)
  if(NOT LAST_OUT MATCHES "\"${key}\"")
    message(FATAL_ERROR "solve --json lacks ${key}: ${LAST_OUT}")
  endif()
endforeach()
if(NOT EXISTS ${WORK}/toy_policy.json)
  message(FATAL_ERROR "policy not written")
endif()
# The columns CLP held (the rest priced out) are reported beside the LP's shape.
foreach(key lp_cols_loaded lp_nonzeros_loaded lp_pricing_rounds)
  if(NOT LAST_OUT MATCHES "\"${key}\"")
    message(FATAL_ERROR "solve --json lacks ${key}: ${LAST_OUT}")
  endif()
endforeach()

# --battery-rounding floor without --battery-levels takes the fine grid (1001 levels); with it, the
# grid given; a scenario already in floor keeps its own.
expect_run(0 ARGS solve --scenario ${SC}/toy.json --battery-rounding floor EXPECT_STDOUT "discretization  1001 battery levels")
expect_run(0 ARGS solve --scenario ${SC}/toy.json --battery-rounding floor --battery-levels 51
           EXPECT_STDOUT "discretization  51 battery levels")
expect_run(0 ARGS evaluate --scenario ${SC}/toy.json --battery-rounding floor --trials 10
           EXPECT_STDOUT "1001 battery levels \\(floor\\)")
string(REPLACE "\"battery_rounding\": \"cell\"" "\"battery_rounding\": \"floor\"" toy_floor "${toy}")
file(WRITE ${WORK}/toy_floor.json "${toy_floor}")
expect_run(0 ARGS solve --scenario ${WORK}/toy_floor.json --battery-rounding floor EXPECT_STDOUT "discretization  [0-9]+ battery levels")
if(LAST_OUT MATCHES "discretization  1001 battery levels")
  message(FATAL_ERROR "a floor scenario's own grid was replaced: ${LAST_OUT}")
endif()

# Infeasible: exit 3, min_risk reported, no policy file written.
file(READ ${SC}/toy.json toy)
string(REPLACE "\"battery_j\": 60000.0" "\"battery_j\": 30000.0" small "${toy}")
file(WRITE ${WORK}/small.json "${small}")
expect_run(3 ARGS solve --scenario ${WORK}/small.json --delta 0.0 --json --out ${WORK}/never.json EXPECT_STDOUT "\"min_risk\"" EXPECT_STDERR "infeasible")
if(EXISTS ${WORK}/never.json)
  message(FATAL_ERROR "an infeasible solve wrote a policy")
endif()

# decide: good line, malformed lines answered with an error object, the stream goes on.
file(WRITE ${WORK}/situations.jsonl
"{\"k\": 0, \"energy_j\": 60000.0, \"ugv\": {\"edge\": [\"n0\", \"n0\"], \"offset_m\": 0, \"heading_task\": 1}, \"u\": 0.37}
this is not json
{\"k\": 99, \"energy_j\": 1.0, \"ugv\": {\"edge\": [\"n0\", \"n1\"], \"offset_m\": 10, \"heading_task\": 1}, \"u\": 0.1}
{\"k\": 1, \"energy_j\": 30000.0, \"ugv\": {\"edge\": [\"n0\", \"n1\"], \"offset_m\": 120.5, \"heading_task\": 1}, \"u\": 0.9}
")
expect_run(0 ARGS decide --policy ${WORK}/toy_policy.json STDIN ${WORK}/situations.jsonl)
# CMake lists split on ';' and treat brackets specially: neutralize them before splitting lines.
string(REPLACE ";" "," flat "${LAST_OUT}")
string(REPLACE "[" "(" flat "${flat}")
string(REPLACE "]" ")" flat "${flat}")
string(REGEX MATCHALL "[^\n]+" lines "${flat}")
list(LENGTH lines n)
if(NOT n EQUAL 4)
  message(FATAL_ERROR "decide: expected 4 answers, got ${n}: ${LAST_OUT}")
endif()
list(GET lines 0 l0)
list(GET lines 1 l1)
list(GET lines 2 l2)
list(GET lines 3 l3)
if(NOT l0 MATCHES "\"action\"" OR NOT l0 MATCHES "\"probabilities\"" OR NOT l0 MATCHES "\"battery_level\":20")
  message(FATAL_ERROR "decide line 1: ${l0}")
endif()
if(NOT l1 MATCHES "\"error\":\"line 2: invalid JSON")
  message(FATAL_ERROR "decide line 2: ${l1}")
endif()
if(NOT l2 MATCHES "\"error\":\"line 3: k = 99")
  message(FATAL_ERROR "decide line 3: ${l2}")
endif()
if(NOT l3 MATCHES "\"action\"")
  message(FATAL_ERROR "decide line 4: ${l3}")
endif()

# A policy used with another scenario: hash mismatch, exit 1.
expect_run(1 ARGS decide --policy ${WORK}/toy_policy.json --scenario ${SC}/isr_paper_short.json STDIN ${WORK}/situations.jsonl
           EXPECT_STDERR "was solved for scenario \"toy\"")
# A missing policy file.
expect_run(1 ARGS decide --policy ${WORK}/nope.json STDIN ${WORK}/situations.jsonl EXPECT_STDERR "cannot open policy file")

# --disturbance (docs/simulation.md): a bad spec is a bad command line (exit 2) whose message names
# the field; an extra task outside the scenario's tour too; the world changes, the output names it.
expect_run(2 ARGS simulate --policy ${WORK}/toy_policy.json --disturbance ugv_stop:600:-5
           EXPECT_STDERR "N \\(stop duration \\[s\\]\\) must be > 0, got -5")
expect_run(2 ARGS evaluate --policy ${WORK}/toy_policy.json --trials 10 --disturbance ugv_speed:0.5 --disturbance ugv_speed:0.6
           EXPECT_STDERR "ugv_speed is given twice")
expect_run(2 ARGS render --policy ${WORK}/toy_policy.json --disturbance warp:3 EXPECT_STDERR "unknown kind \"warp\"")
expect_run(2 ARGS simulate --policy ${WORK}/toy_policy.json --disturbance extra_task:99:0:0
           EXPECT_STDERR "K \\(tour node the UAV leaves\\) must be in \\[0, ")
expect_run(2 ARGS evaluate --policy ${WORK}/toy_policy.json --mode model --trials 10 --disturbance ugv_speed:0.5
           EXPECT_STDERR "needs --mode physical")
# The announced task point (new_task): the same checks; "given twice" whatever the first value.
expect_run(2 ARGS simulate --policy ${WORK}/toy_policy.json --disturbance new_task:99:0:0
           EXPECT_STDERR "disturbance \"new_task:99:0:0\": K \\(tour node the UAV leaves\\) must be in \\[0, ")
expect_run(2 ARGS evaluate --policy ${WORK}/toy_policy.json --trials 10 --disturbance new_task:1:0
           EXPECT_STDERR "expected new_task:K:X:Y \\(3 fields after \"new_task:\"\\), got 2")
expect_run(2 ARGS evaluate --policy ${WORK}/toy_policy.json --trials 10 --disturbance new_task:1:0:nan
           EXPECT_STDERR "Y \\[m\\] must be a finite number, got nan")
expect_run(2 ARGS simulate --policy ${WORK}/toy_policy.json --disturbance extra_task:1:0:0 --disturbance new_task:1:5:5
           EXPECT_STDERR "tour node 1 already has an extra task point")
expect_run(2 ARGS evaluate --policy ${WORK}/toy_policy.json --trials 10 --disturbance ugv_speed:1 --disturbance ugv_speed:1
           EXPECT_STDERR "ugv_speed is given twice")
expect_run(0 ARGS simulate --policy ${WORK}/toy_policy.json --seed 3 --json --disturbance new_task:1:2250:2000
           EXPECT_STDOUT "\"disturbances\":\\[\"new_task:1:2250:2000\"\\]")
expect_run(0 ARGS simulate --policy ${WORK}/toy_policy.json --seed 3 --json)
string(REGEX MATCH "\"total_time_s\":[0-9.e+]+" plain_time "${LAST_OUT}")
expect_run(0 ARGS simulate --policy ${WORK}/toy_policy.json --seed 3 --json --disturbance ugv_stop:0:300
           --disturbance extra_task:0:500:500 EXPECT_STDOUT "\"disturbances\":\\[\"ugv_stop:0:300\",\"extra_task:0:500:500\"\\]")
string(REGEX MATCH "\"total_time_s\":[0-9.e+]+" disturbed_time "${LAST_OUT}")
if(plain_time STREQUAL "" OR plain_time STREQUAL disturbed_time)
  message(FATAL_ERROR "the disturbances changed nothing: ${plain_time} vs ${disturbed_time}")
endif()
expect_run(0 ARGS evaluate --policy ${WORK}/toy_policy.json --trials 20 --disturbance uav_energy_bias:1.1
           EXPECT_STDOUT "disturbances: uav_energy_bias:1.1")

rdv_add_program(rdv_plan main.cpp options.cpp plan.cpp validate.cpp solve.cpp decide.cpp simulate.cpp evaluate.cpp evaluate_fleet.cpp
                fleet.cpp fleet_commands.cpp compare.cpp sweep.cpp render.cpp)
target_link_libraries(rdv_plan PRIVATE rdv::mission CLI11::CLI11)

rdv_add_program(rdv_plan main.cpp commands.cpp eval_commands.cpp)
target_link_libraries(rdv_plan PRIVATE rdv::mission CLI11::CLI11)

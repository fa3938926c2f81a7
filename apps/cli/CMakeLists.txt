add_executable(boldray main.cpp scene_setup.cpp info_command.cpp render_command.cpp synth.cpp
                       synth_command.cpp demo_command.cpp bench_command.cpp)
target_link_libraries(boldray PRIVATE boldray::cpu CLI11::CLI11 nlohmann_json::nlohmann_json
                                      TBB::tbb boldray::warnings)

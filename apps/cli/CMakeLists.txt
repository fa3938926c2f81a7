# The boldray executable: each command a file, the engine's options bound to CLI11 in one.
add_executable(boldray main.cpp cli_options.cpp info_command.cpp render_command.cpp
                       synth_command.cpp demo_command.cpp bench_command.cpp view_command.cpp)
target_link_libraries(boldray PRIVATE boldray::engine boldray::viewer CLI11::CLI11
                                      nlohmann_json::nlohmann_json TBB::tbb boldray::warnings)

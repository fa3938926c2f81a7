# What the commands and the viewer share: loading a pair of files into a scene, and the
# synthetic datasets.
add_library(boldray_app_support STATIC scene_setup.cpp synth.cpp movie.cpp)
add_library(boldray::app_support ALIAS boldray_app_support)
target_include_directories(boldray_app_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boldray_app_support PUBLIC boldray::cpu CLI11::CLI11 PRIVATE TBB::tbb
                                                 boldray::warnings)

add_executable(boldray main.cpp info_command.cpp render_command.cpp synth_command.cpp
                       demo_command.cpp bench_command.cpp view_command.cpp)
target_link_libraries(boldray PRIVATE boldray::app_support boldray::viewer CLI11::CLI11
                                      nlohmann_json::nlohmann_json TBB::tbb boldray::warnings)

# What front ends share beyond the engine: its options as command-line words (CLI11). Not in
# libboldray.so, whose interface is the standard library only. An object library, so that each
# front end takes its engine from where it links it: the CLI statically, the Python module from
# libboldray.so (one copy of the engine there, which finds its data beside the library).
add_library(boldray_frontend OBJECT command_line.cpp follow_options.cpp scene_file.cpp
                                    web_export.cpp)
add_library(boldray::frontend ALIAS boldray_frontend)
target_include_directories(boldray_frontend PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(boldray_frontend PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json boldray::warnings)

# What front ends share beyond the engine: its options as command-line words (CLI11). Not in
# libboldray.so, whose interface is the standard library only.
add_library(boldray_frontend STATIC command_line.cpp)
add_library(boldray::frontend ALIAS boldray_frontend)
target_link_libraries(boldray_frontend PUBLIC boldray::engine PRIVATE CLI11::CLI11 boldray::warnings)

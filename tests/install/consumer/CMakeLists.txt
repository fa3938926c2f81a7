# An outside program built against the installed boldray package (tests/install/install_test.sh).
cmake_minimum_required(VERSION 3.25)
project(boldray_consumer LANGUAGES CXX)
find_package(boldray CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE boldray::boldray)

# The interactive viewer: GLFW window, OpenGL 3.3 core, Dear ImGui (Debian's libimgui-dev ships
# the GLFW and OpenGL 3 backends inside libimgui.a; their headers under imgui/backends/).
find_package(glfw3 REQUIRED)
find_package(OpenGL REQUIRED)
pkg_check_modules(imgui REQUIRED IMPORTED_TARGET imgui)

# Its window-free part: what is loaded, the view's state, slices, the script and the controller
# that runs it (tested and fuzzed without a window).
add_library(boldray_viewer_core STATIC session.cpp live_feed.cpp view_state.cpp slices.cpp script.cpp
                                       controller.cpp)
add_library(boldray::viewer_core ALIAS boldray_viewer_core)
target_include_directories(boldray_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boldray_viewer_core PUBLIC boldray::engine boldray::frontend boldray::figure
                      PRIVATE boldray::warnings)

add_library(boldray_viewer STATIC render_worker.cpp file_browser.cpp viewer_app.cpp panel.cpp
                                  gpu_frames.cpp panel_activity.cpp panel_clusters.cpp panel_model.cpp
                                  panel_layers.cpp)
add_library(boldray::viewer ALIAS boldray_viewer)
target_link_libraries(boldray_viewer PUBLIC boldray::viewer_core
                      PRIVATE boldray::gl glfw OpenGL::GL PkgConfig::imgui nlohmann_json::nlohmann_json
                              boldray::warnings)

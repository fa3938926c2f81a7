# The engine: a study from files to scenes, views, backends by name, movies and synthetic data —
# everything a front end needs, and nothing of CLI11, GLFW, ImGui, Python or the browser.
add_library(boldray_engine STATIC options.cpp study.cpp view.cpp session.cpp backends.cpp overlays.cpp
                                  info.cpp movie.cpp synth.cpp synth_realistic.cpp clusters.cpp glm.cpp
                                  live_run.cpp)
add_library(boldray::engine ALIAS boldray_engine)
target_link_libraries(boldray_engine PUBLIC boldray::cpu boldray::model PRIVATE nlohmann_json::nlohmann_json
                                                          boldray::warnings)
# The GPU backend by name: headless (EGL) natively; in the browser only in the page's WebGL2
# context (RendererContext::Current).
target_link_libraries(boldray_engine PRIVATE boldray::gl)
target_compile_definitions(boldray_engine PRIVATE BOLDRAY_HAS_GL=1)
if(NOT EMSCRIPTEN)
  target_compile_definitions(boldray_engine PRIVATE BOLDRAY_HAS_HEADLESS_GL=1)
endif()

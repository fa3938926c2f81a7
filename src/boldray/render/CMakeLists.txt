add_library(boldray_render STATIC camera.cpp frame.cpp framing.cpp scene.cpp renderer.cpp)
add_library(boldray::render ALIAS boldray_render)
target_link_libraries(boldray_render PUBLIC boldray::appearance PRIVATE boldray::warnings)

# The GPU ray caster: OpenGL 4.5 core through libglvnd's libOpenGL and EGL (headless). Its
# shaders are the .glsl files in shaders/, embedded at build time; each compiles as GLSL 4.50
# core and as GLSL ES 3.00 (tests/render/check_shaders.sh checks both with glslangValidator).
# The web build: WebGL2 through Emscripten's GL library, in a context the page's worker makes.
if(NOT EMSCRIPTEN)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
endif()

set(boldray_gl_shaders prelude_gl450 prelude_es300 fullscreen.vert raycast.frag)
set(boldray_gl_embedded)
foreach(shader IN LISTS boldray_gl_shaders)
  string(MAKE_C_IDENTIFIER "k_${shader}" symbol)
  set(input ${CMAKE_CURRENT_SOURCE_DIR}/shaders/${shader}.glsl)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/shaders/${shader}.cpp)
  add_custom_command(OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} -DNAME=${symbol}
            -DNAMESPACE=boldray::gl::shaders -P ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    DEPENDS ${input} ${PROJECT_SOURCE_DIR}/cmake/embed_text.cmake
    COMMENT "Embedding shader ${shader}.glsl")
  list(APPEND boldray_gl_embedded ${output})
endforeach()

add_library(boldray_gl STATIC gl_context.cpp gl_program.cpp gl_textures.cpp gl_renderer.cpp
                              ${boldray_gl_embedded})
add_library(boldray::gl ALIAS boldray_gl)
target_link_libraries(boldray_gl PUBLIC boldray::render PRIVATE boldray::warnings)
if(NOT EMSCRIPTEN)
  target_link_libraries(boldray_gl PUBLIC OpenGL::OpenGL OpenGL::EGL)
endif()
set_property(GLOBAL PROPERTY BOLDRAY_SHADER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/shaders)

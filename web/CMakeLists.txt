# The browser's engine: boldray.js + boldray.wasm (+ boldray.worker.js with threads), a
# modularized Emscripten module (createBoldray) that the page's worker loads. The colour maps
# ride inside it at /boldray/colormaps (module.cpp sets BOLDRAY_DATA_DIR=/boldray). The GPU
# backend draws with WebGL2 in the context the worker registers with Emscripten's GL.
add_executable(boldray_web module.cpp ${PROJECT_SOURCE_DIR}/src/boldray/boldray.cpp)
target_compile_definitions(boldray_web PRIVATE BOLDRAY_VERSION="${PROJECT_VERSION}")
set_target_properties(boldray_web PROPERTIES OUTPUT_NAME boldray SUFFIX .js)
target_link_libraries(boldray_web PRIVATE boldray::engine boldray::gl boldray::frontend CLI11::CLI11
                                          boldray::warnings)
target_link_options(boldray_web PRIVATE
  --bind -sMODULARIZE=1 -sEXPORT_NAME=createBoldray -sENVIRONMENT=web,worker
  -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=256MB -sMAXIMUM_MEMORY=4GB -sTOTAL_STACK=8MB
  -sFORCE_FILESYSTEM=1 "-sEXPORTED_RUNTIME_METHODS=['FS','GL']"
  -sMIN_WEBGL_VERSION=2 -sMAX_WEBGL_VERSION=2
  --embed-file ${PROJECT_SOURCE_DIR}/data/colormaps@/boldray/colormaps)
if(BOLDRAY_WEB_THREADS)
  target_link_options(boldray_web PRIVATE -sPTHREAD_POOL_SIZE=navigator.hardwareConcurrency
                                          -sDEFAULT_PTHREAD_STACK_SIZE=4MB)
endif()

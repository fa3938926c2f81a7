# build_paths.cpp: the configured folders (build_paths.h says why they are a file of their own).
configure_file(build_paths.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/build_paths.cpp @ONLY)
add_library(boldray_util STATIC bulk_memory.cpp error.cpp html.cpp math.cpp process.cpp progress.cpp
                                thread_pool.cpp parse.cpp ${CMAKE_CURRENT_BINARY_DIR}/build_paths.cpp)
add_library(boldray::util ALIAS boldray_util)
target_include_directories(boldray_util PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(boldray_util PRIVATE boldray::warnings)
# util/parallel.h: oneTBB natively; in the WebAssembly build (Debian 12's oneTBB predates its
# Emscripten support) the thread pool of util/thread_pool.h.
if(EMSCRIPTEN)
  target_compile_definitions(boldray_util PUBLIC BOLDRAY_PARALLEL_POOL=1)
else()
  target_link_libraries(boldray_util PUBLIC TBB::tbb)
endif()

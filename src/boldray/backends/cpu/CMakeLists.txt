add_library(boldray_cpu STATIC reference_stages.cpp reference_renderer.cpp fast_kernel.cpp
                               fast_tables.cpp fast_skip_grid.cpp fast_tiles.cpp fast_renderer.cpp)
add_library(boldray::cpu ALIAS boldray_cpu)
target_link_libraries(boldray_cpu PUBLIC boldray::render PRIVATE hwy::hwy boldray::warnings)
if(EMSCRIPTEN)
  # The kernel neither throws nor catches; without Emscripten's JavaScript exception wrappers
  # around its calls it runs faster.
  set_source_files_properties(fast_kernel.cpp PROPERTIES COMPILE_OPTIONS -fno-exceptions)
endif()

# One folder = one layer = one target; each links only the layers below it.
add_subdirectory(util)
add_subdirectory(io)
add_subdirectory(volume)
add_subdirectory(model)
add_subdirectory(appearance)
add_subdirectory(render)
add_subdirectory(backends/cpu)
add_subdirectory(backends/gl)
add_subdirectory(engine)
add_subdirectory(frontend)
if(NOT EMSCRIPTEN)
  add_subdirectory(figure)
  add_subdirectory(batch)
endif()
if(EMSCRIPTEN)
  return()  # no shared libraries in WebAssembly: web/ links the layers
endif()

# The installed library: every layer above in one shared libboldray.so (their archives whole,
# built position-independent), with only standard-library headers in its interface.
set(boldray_layers boldray_util boldray_io boldray_volume boldray_model boldray_appearance boldray_render
                   boldray_cpu boldray_gl boldray_engine)
set(boldray_archives)
foreach(layer IN LISTS boldray_layers)
  list(APPEND boldray_archives $<TARGET_FILE:${layer}>)
endforeach()
add_library(boldray_library SHARED boldray.cpp)
add_library(boldray::boldray ALIAS boldray_library)
set_target_properties(boldray_library PROPERTIES OUTPUT_NAME boldray EXPORT_NAME boldray
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_compile_definitions(boldray_library PRIVATE BOLDRAY_VERSION="${PROJECT_VERSION}")
target_include_directories(boldray_library PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(boldray_library PUBLIC cxx_std_20)
target_link_libraries(boldray_library PRIVATE -Wl,--whole-archive ${boldray_archives}
                                              -Wl,--no-whole-archive ${boldray_layers}
                                              boldray::warnings)

# The Python module: `PYTHONPATH=build/python /usr/bin/python3 -c "import boldray"` in the build
# tree; `cmake --install` puts the package into BOLDRAY_PYTHON_DIR under the prefix.

set(boldray_python_tree ${CMAKE_BINARY_DIR}/python/boldray)
pybind11_add_module(boldray_python MODULE NO_EXTRAS module.cpp)
set_target_properties(boldray_python PROPERTIES OUTPUT_NAME _boldray
                      LIBRARY_OUTPUT_DIRECTORY ${boldray_python_tree})
# The installed module links the installed libboldray.so: it finds the colour maps beside it.
target_link_libraries(boldray_python PRIVATE boldray::boldray boldray::frontend boldray::figure
                                             boldray::warnings)
# The package's Python beside the module, copied again whenever it changes.
add_custom_command(OUTPUT ${boldray_python_tree}/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${boldray_python_tree}
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/boldray/__init__.py
                           ${boldray_python_tree}/__init__.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/boldray/__init__.py)
add_custom_target(boldray_python_package ALL DEPENDS ${boldray_python_tree}/__init__.py)
add_dependencies(boldray_python boldray_python_package)

# Debian's python3 reads /usr/lib/python3/dist-packages and /usr/local/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(boldray_python_default lib/python3/dist-packages)
else()
  set(boldray_python_default
      lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(BOLDRAY_PYTHON_DIR ${boldray_python_default} CACHE STRING
    "Where `cmake --install` puts the boldray package, under the prefix")
# Finds the installed libboldray.so relative to itself, wherever the prefix is.
file(RELATIVE_PATH boldray_python_to_lib ${CMAKE_INSTALL_PREFIX}/${BOLDRAY_PYTHON_DIR}/boldray
     ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR})
set_target_properties(boldray_python PROPERTIES INSTALL_RPATH "$ORIGIN/${boldray_python_to_lib}")
install(TARGETS boldray_python LIBRARY DESTINATION ${BOLDRAY_PYTHON_DIR}/boldray)
install(FILES boldray/__init__.py DESTINATION ${BOLDRAY_PYTHON_DIR}/boldray)

# Figures drawn with cairo (vector and raster, with text): the model's design matrix, a picture's
# furniture (colour bars, orientation labels, scale bar) and a study's figures of several views.
# Native only (Debian's cairo; the web page draws its own). An object library, as
# boldray::frontend is: each front end takes the engine from where it links it (the CLI
# statically, the Python module from libboldray.so).
add_library(boldray_figure OBJECT design_plot.cpp furniture.cpp figure_canvas.cpp font_caches.cpp
                                  study_figure.cpp)
add_library(boldray::figure ALIAS boldray_figure)
target_include_directories(boldray_figure PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(boldray_figure PUBLIC PkgConfig::cairo PkgConfig::fontconfig
                      PRIVATE boldray::warnings)

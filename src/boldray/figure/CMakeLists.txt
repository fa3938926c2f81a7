# Figures drawn with cairo (vector and raster, with text): the model's design matrix and a
# picture's furniture (colour bars, orientation labels, scale bar). Native only (Debian's cairo;
# the web page draws its own).
add_library(boldray_figure STATIC design_plot.cpp furniture.cpp figure_canvas.cpp font_caches.cpp)
add_library(boldray::figure ALIAS boldray_figure)
target_link_libraries(boldray_figure PUBLIC boldray::model boldray::render
                      PRIVATE PkgConfig::cairo PkgConfig::fontconfig boldray::warnings)

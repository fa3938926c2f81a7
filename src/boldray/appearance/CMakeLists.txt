add_library(boldray_appearance STATIC colormap.cpp transfer_function.cpp auto_defaults.cpp)
add_library(boldray::appearance ALIAS boldray_appearance)
target_link_libraries(boldray_appearance PUBLIC boldray::volume PRIVATE nlohmann_json::nlohmann_json boldray::warnings)

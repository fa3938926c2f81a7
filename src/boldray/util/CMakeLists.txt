add_library(boldray_util STATIC bulk_memory.cpp error.cpp html.cpp math.cpp process.cpp progress.cpp)
add_library(boldray::util ALIAS boldray_util)
target_include_directories(boldray_util PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(boldray_util PUBLIC TBB::tbb PRIVATE boldray::warnings)

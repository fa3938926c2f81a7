add_library(boldray_cpu STATIC reference_stages.cpp reference_renderer.cpp fast_kernel.cpp
                               fast_renderer.cpp)
add_library(boldray::cpu ALIAS boldray_cpu)
target_link_libraries(boldray_cpu PUBLIC boldray::render PRIVATE TBB::tbb hwy::hwy boldray::warnings)

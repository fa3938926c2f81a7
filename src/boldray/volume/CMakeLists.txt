add_library(boldray_volume STATIC volume.cpp spatial_smoothing.cpp world_transform.cpp functional_series.cpp realign.cpp statistics.cpp activity.cpp macrocell_grid.cpp bricked_volume.cpp
                                  cluster_table.cpp label_atlas.cpp weighted_sum.cpp)
add_library(boldray::volume ALIAS boldray_volume)
target_link_libraries(boldray_volume PUBLIC boldray::io PRIVATE hwy::hwy Eigen3::Eigen boldray::warnings)

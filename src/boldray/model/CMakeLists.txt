# The statistical model of a run: events, HRFs, the design matrix, the GLM fit and contrasts.
add_library(boldray_model STATIC events.cpp hrf.cpp design.cpp glm.cpp live_glm.cpp
                                 contrast.cpp confounds.cpp threshold.cpp)
add_library(boldray::model ALIAS boldray_model)
target_link_libraries(boldray_model PUBLIC boldray::io PRIVATE Eigen3::Eigen Boost::headers
                                                              boldray::warnings)

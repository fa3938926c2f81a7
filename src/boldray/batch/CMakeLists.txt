# Whole studies: a BIDS dataset's runs, each rendered into its own folder with a record, and the
# report made from the records. Above the engine; the CLI's `batch` hands the runs out (MPI there).
add_library(boldray_batch STATIC bids_dataset.cpp run_job.cpp report.cpp group.cpp)
add_library(boldray::batch ALIAS boldray_batch)
target_include_directories(boldray_batch PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(boldray_batch PUBLIC boldray::engine PRIVATE boldray::figure nlohmann_json::nlohmann_json
                                                          boldray::warnings)

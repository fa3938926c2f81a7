# The benchmarks (`boldray bench`: the paper's tables, scaling, large runs, the kernel's ceiling,
# batch): a target of their own, which the executable links.
add_library(boldray_bench STATIC bench_command.cpp bench_measure.cpp bench_large.cpp
                                 bench_ceiling.cpp bench_batch.cpp bench_layers.cpp
                                 bench_live.cpp)
target_link_libraries(boldray_bench PRIVATE boldray::engine boldray::gl CLI11::CLI11
                                            nlohmann_json::nlohmann_json boldray::warnings)
# The boldray executable: each command a file; the options come from boldray::frontend.
add_executable(boldray main.cpp info_command.cpp render_command.cpp
                       synth_command.cpp demo_command.cpp view_command.cpp
                       batch_command.cpp batch_dispatch.cpp export_command.cpp
                       clusters_command.cpp options_command.cpp glm_command.cpp
                       colormaps_command.cpp figure_command.cpp lightbox.cpp)
target_link_libraries(boldray PRIVATE boldray_bench boldray::frontend boldray::engine boldray::gl
                                      boldray::viewer CLI11::CLI11 nlohmann_json::nlohmann_json
                                      boldray::batch boldray::figure boldray::warnings)
# `mpirun -n N boldray batch`: MPI's C interface (OpenMPI from Debian), when the build has it.
if(BOLDRAY_MPI)
  target_link_libraries(boldray PRIVATE MPI::MPI_CXX)
  target_compile_definitions(boldray PRIVATE BOLDRAY_HAS_MPI=1)
endif()
# Every command includes CLI11 (header-only: ~5 s of a compiler run) and the engine's headers, so
# they compile a few files to a run (CMake's unity build): two runs, one per core of the 2-core
# machine, instead of one per file — the CLI's objects took 136 s of compiler time, 50 s this way.
# Names private to a file must then differ between files (anonymous namespaces are shared).
set_target_properties(boldray PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
set_target_properties(boldray_bench PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)

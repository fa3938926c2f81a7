find_package(GTest REQUIRED)
include(GoogleTest)

add_library(boldray_test_support STATIC support/test_support.cpp support/nibabel_compare.cpp)
target_include_directories(boldray_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(boldray_test_support PUBLIC boldray::engine GTest::gtest nlohmann_json::nlohmann_json
                                                  PRIVATE boldray::warnings)
# PRIVATE: only test_support.cpp names the checkout's folders (testSourceDir()), so every other
# test object is the same in any clone and comes from the compiler cache.
target_compile_definitions(boldray_test_support PRIVATE
  BOLDRAY_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  BOLDRAY_TEST_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}"
  BOLDRAY_EXECUTABLE="$<TARGET_FILE:boldray>")

# Under the sanitizers: GCC 12's runtime intercepts __tls_get_addr and, when a dynamic TLS block
# of a dlopen'd library (Mesa's driver) happens to start 16 bytes into a page, takes it for a
# pre-2.25 glibc header and reads a bogus range; LeakSanitizer's scan at exit then crashes ("Tracer
# caught signal 11", after a GL test had passed, seen in CI). Fixed in GCC 14 and LLVM 17; here
# the interceptor is turned off, which leaves every other check on.
set(boldray_test_environment "")
if(BOLDRAY_SANITIZE)
  set(boldray_test_environment ENVIRONMENT ASAN_OPTIONS=intercept_tls_get_addr=0)
endif()

# The synthetic datasets (synth 1 and 2), made once per tree through the engine by a fixture that
# every test reading them requires (test::syntheticDataset finds them).
add_executable(boldray_make_datasets support/make_datasets.cpp)
target_link_libraries(boldray_make_datasets PRIVATE boldray::engine boldray::warnings)
add_test(NAME make_synthetic_datasets
         COMMAND boldray_make_datasets ${CMAKE_CURRENT_BINARY_DIR}/datasets)
set_tests_properties(make_synthetic_datasets PROPERTIES FIXTURES_SETUP synthetic_datasets
                     LABELS "unit;render;e2e;gpu;python" TIMEOUT 300 ${boldray_test_environment})

# One executable per kind of test, its tests labelled LABEL (ctest -L: unit, render, e2e, gpu, web,
# python; scripts/test.sh --quick runs unit and render). RUNS_CLI: its tests run the boldray
# executable, which is then built first. DATASETS: they read the synthetic datasets. PROCESSORS: cores each test takes (llvmpipe, the GPU
# backend without a GPU, draws on every core).
function(boldray_add_test_executable name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "RUNS_CLI;DATASETS" "LABEL;PROCESSORS" "")
  add_executable(${name} ${arg_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE boldray_test_support GTest::gtest_main boldray::warnings)
  if(arg_RUNS_CLI)
    add_dependencies(${name} boldray)
  endif()
  if(NOT arg_PROCESSORS)
    set(arg_PROCESSORS 1)
  endif()
  set(fixtures "")
  if(arg_DATASETS)
    set(fixtures FIXTURES_REQUIRED synthetic_datasets)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 300 LABELS ${arg_LABEL} PROCESSORS ${arg_PROCESSORS}
                                  ${fixtures} ${boldray_test_environment})
endfunction()

boldray_add_test_executable(boldray_unit_tests
  unit/math_test.cpp unit/nifti_read_test.cpp unit/nifti_errors_test.cpp unit/nibabel_oracle_test.cpp
  unit/alignment_test.cpp unit/sampler_test.cpp unit/appearance_test.cpp unit/nibabel_parity_test.cpp
  unit/activity_test.cpp unit/bricked_storage_test.cpp unit/gzip_index_test.cpp unit/util_test.cpp
  unit/parallel_test.cpp unit/design_test.cpp unit/glm_test.cpp
  unit/command_line_test.cpp LABEL unit)
target_link_libraries(boldray_unit_tests PRIVATE boldray::frontend boldray::model)
boldray_add_test_executable(boldray_render_tests
  render/analytic_test.cpp render/functional_test.cpp render/golden_test.cpp
  render/fast_vs_reference_test.cpp render/features_test.cpp LABEL render DATASETS)
# The GPU backend against the reference: on llvmpipe here, which takes every core.
boldray_add_test_executable(boldray_gpu_tests render/gpu_vs_reference_test.cpp
                            LABEL gpu PROCESSORS 2 DATASETS)
target_link_libraries(boldray_gpu_tests PRIVATE boldray::gl)

# Every shader compiles as GLSL 4.50 core and as GLSL ES 3.00 (WebGL2), checked by glslangValidator.
get_property(shader_dir GLOBAL PROPERTY BOLDRAY_SHADER_DIR)
add_test(NAME shaders_both_profiles
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/render/check_shaders.sh ${shader_dir}
                 ${CMAKE_CURRENT_BINARY_DIR}/shaders_both_profiles)
set_tests_properties(shaders_both_profiles PROPERTIES LABELS unit)
boldray_add_test_executable(boldray_cli_tests cli/cli_test.cpp LABEL e2e RUNS_CLI DATASETS)
boldray_add_test_executable(boldray_engine_tests engine/study_test.cpp LABEL render DATASETS)

# The viewer in a real window under Xvfb (scripts/install-deps.sh --test installs xvfb).
add_test(NAME viewer_window
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer_test.py
                 $<TARGET_FILE:boldray> ${CMAKE_CURRENT_BINARY_DIR}/viewer_window)
set_tests_properties(viewer_window PROPERTIES TIMEOUT 600 LABELS e2e PROCESSORS 2
                                               ${boldray_test_environment})
boldray_add_test_executable(boldray_viewer_tests viewer/viewer_unit_test.cpp
                            viewer/viewer_controller_test.cpp LABEL unit DATASETS)
target_link_libraries(boldray_viewer_tests PRIVATE boldray::viewer_core)

# Movies (ffmpeg, ffprobe) and statistical maps through the executable.
add_test(NAME movies_and_maps
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/movie_test.py
                 $<TARGET_FILE:boldray> ${CMAKE_CURRENT_BINARY_DIR}/movies_and_maps)
set_tests_properties(movies_and_maps PROPERTIES TIMEOUT 600 LABELS e2e ${boldray_test_environment})

# `boldray clusters` against scipy's ndimage.label and nibabel's atlas lookups.
add_test(NAME clusters_oracle
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/clusters_test.py
                 $<TARGET_FILE:boldray> ${CMAKE_CURRENT_BINARY_DIR}/clusters_oracle)
set_tests_properties(clusters_oracle PROPERTIES TIMEOUT 600 LABELS e2e ${boldray_test_environment})

# `boldray glm` on realistic and null runs, read back with nibabel.
add_test(NAME glm_realistic
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/glm_test.py
                 $<TARGET_FILE:boldray> ${CMAKE_CURRENT_BINARY_DIR}/glm_realistic
                 $<$<BOOL:${BOLDRAY_SANITIZE}>:quick>)
set_tests_properties(glm_realistic PROPERTIES TIMEOUT 600 LABELS e2e ${boldray_test_environment})

# Whole studies: `boldray batch` over a synthetic BIDS dataset in one process (also under the
# sanitizers: it is our code end to end), and over `mpirun -n 3` (Release only: OpenMPI's own
# allocations are not ours to check).
add_test(NAME batch_single
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/batch/batch_test.py single
                 $<TARGET_FILE:boldray> ${CMAKE_CURRENT_BINARY_DIR}/batch_single)
set_tests_properties(batch_single PROPERTIES TIMEOUT 600 LABELS e2e ${boldray_test_environment})
if(BOLDRAY_MPI AND NOT BOLDRAY_SANITIZE)
  add_test(NAME batch_mpi
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/batch/batch_test.py mpi
                   $<TARGET_FILE:boldray> ${CMAKE_CURRENT_BINARY_DIR}/batch_mpi)
  set_tests_properties(batch_mpi PROPERTIES TIMEOUT 600 LABELS e2e PROCESSORS 2)
endif()

# Install, build an outside program against the CMake package, make the .deb. It tests packaging,
# not memory safety: the sanitizer build skips it (an outside program would need ASan's runtime).
if(NOT BOLDRAY_SANITIZE)
  add_test(NAME install_and_consume
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/install_and_consume ${PROJECT_SOURCE_DIR})
  set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600 LABELS e2e)
endif()

# The Python module with pytest, against the executable (Release only: a sanitized module would
# need ASan's runtime preloaded into the interpreter).
if(BOLDRAY_PYTHON AND NOT BOLDRAY_SANITIZE)
  add_test(NAME python_module
           COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_module PROPERTIES TIMEOUT 600 LABELS python
    FIXTURES_REQUIRED synthetic_datasets
    ENVIRONMENT "BOLDRAY_TEST_DATASETS=${CMAKE_CURRENT_BINARY_DIR}/datasets;PYTHONPATH=${CMAKE_BINARY_DIR}/python;BOLDRAY=$<TARGET_FILE:boldray>;BOLDRAY_TEST_WORK=${CMAKE_CURRENT_BINARY_DIR}/python_module;BOLDRAY_WEB_SITE=${BOLDRAY_WEB_SITE}")
endif()

# The web page in Debian's headless Chromium (web/tests/browser.mjs), against this build's CLI. It
# needs the site scripts/web.sh builds and web/'s npm packages (scripts/test.sh makes both). A
# browser test, not a memory-safety one: the sanitizer build skips it (the WASM engine is not the
# sanitized one anyway).
if(NOT BOLDRAY_SANITIZE)
  foreach(case parity parity-single-thread webgl-parity bad-file touch export export-firefox
               notebook)
    add_test(NAME web_${case}
             COMMAND node ${PROJECT_SOURCE_DIR}/web/tests/browser.mjs ${case} --site ${BOLDRAY_WEB_SITE}
                     --boldray $<TARGET_FILE:boldray>)
    set_tests_properties(web_${case} PROPERTIES TIMEOUT 300 LABELS web PROCESSORS 2)
  endforeach()
endif()

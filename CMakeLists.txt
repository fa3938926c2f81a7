cmake_minimum_required(VERSION 3.25)
project(boldray VERSION 0.1.0 LANGUAGES CXX)

include(CTest) # defines BUILD_TESTING (ON by default)
include(GNUInstallDirs)

option(BOLDRAY_WERROR "Treat compiler warnings as errors" OFF)
option(BOLDRAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Every layer goes into the shared libboldray.so as well as into the executable.
if(NOT EMSCRIPTEN)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

# Warnings for every target of the project, as one interface target.
add_library(boldray_warnings INTERFACE)
add_library(boldray::warnings ALIAS boldray_warnings)
target_compile_options(boldray_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wfloat-conversion
$<$<BOOL:${BOLDRAY_WERROR}>:-Werror>)
if(BOLDRAY_SANITIZE)
  target_compile_options(boldray_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(boldray_warnings INTERFACE -fsanitize=address,undefined)
endif()

if(EMSCRIPTEN)
  # The web build (scripts/web.sh): the engine and web/'s module, nothing that needs a desktop.
  include(cmake/web_dependencies.cmake)
else()
  find_package(PkgConfig REQUIRED)
  find_package(ZLIB REQUIRED)
  pkg_check_modules(deflate REQUIRED IMPORTED_TARGET libdeflate)
  find_package(PNG REQUIRED)
  find_package(TBB REQUIRED)
  find_package(hwy REQUIRED)
  find_package(CLI11 REQUIRED)
  find_package(nlohmann_json REQUIRED)
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # the model's linear algebra
  find_package(Boost 1.74 REQUIRED)            # Boost.Math: the t and normal distributions
  pkg_check_modules(cairo REQUIRED IMPORTED_TARGET cairo)  # figures: the design matrix
  pkg_check_modules(fontconfig REQUIRED IMPORTED_TARGET fontconfig)  # its text's fonts
  # `boldray batch` over MPI ranks: on when an MPI (OpenMPI 4.1 in Debian) is installed.
  # Its C interface from C++ (MPI_CXX_SKIP_MPICXX: not the removed C++ bindings).
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
  option(BOLDRAY_MPI "Distribute boldray batch over MPI ranks (mpirun)" ${MPI_CXX_FOUND})
endif()

# Colour maps are data: the build tree and the install tree find them beside the executable.
set(BOLDRAY_DATA_DIR ${CMAKE_SOURCE_DIR}/data)

# The site scripts/web.sh builds: the browser tests open it, `boldray export` embeds its engine.
set(BOLDRAY_WEB_SITE ${PROJECT_SOURCE_DIR}/build-web/site CACHE PATH "The site scripts/web.sh builds")

add_subdirectory(src/boldray)
if(EMSCRIPTEN)
  add_subdirectory(web)
  return()
endif()
add_subdirectory(apps/cli)
add_subdirectory(apps/viewer)

# The Python module (pybind11-dev): on when pybind11 is installed. Built for Debian's python3,
# whose packages (numpy, nibabel) it works with; another python3 may come first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
option(BOLDRAY_PYTHON "Build the Python module (python/)" ${pybind11_FOUND})
if(BOLDRAY_PYTHON)
  add_subdirectory(python)
endif()

include(cmake/install.cmake)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# libFuzzer targets for every parser of untrusted input (clang only; see scripts/fuzz.sh).
option(BOLDRAY_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(BOLDRAY_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

option(BOLDRAY_BUILD_BENCHMARKS "Build the Google Benchmark microbenchmarks (bench/)" OFF)
if(BOLDRAY_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

# The WebAssembly build's dependencies (Emscripten): the libraries the native build takes from
# Debian's -dev packages, compiled here from Debian's source packages (`apt-get source`, which
# scripts/web.sh runs into BOLDRAY_WEB_SOURCES), and the header-only ones from /usr/include.
# Each becomes the imported target name the native build uses, so the layers' CMakeLists are the
# same in both builds.
enable_language(C)  # zlib, libdeflate and libpng
# Every object of the web build: WASM SIMD128 (Highway's WASM target), C++ exceptions (the
# engine's errors reach the page), and shared memory for threads unless BOLDRAY_WEB_THREADS is
# off (the build for pages that are not cross-origin isolated).
option(BOLDRAY_WEB_THREADS "Web build with pthreads (needs a cross-origin isolated page)" ON)
add_compile_options(-msimd128 -mnontrapping-fptoint -fexceptions -DHWY_WANT_WASM2)
add_link_options(-fexceptions)
if(BOLDRAY_WEB_THREADS)
  add_compile_options(-pthread)
  add_link_options(-pthread)
endif()

set(BOLDRAY_WEB_SOURCES "" CACHE PATH "Folder holding Debian's zlib, libdeflate, highway and libpng1.6 sources")
function(boldray_web_source var pattern)
  file(GLOB found LIST_DIRECTORIES true "${BOLDRAY_WEB_SOURCES}/${pattern}")
  if(NOT found)
    message(FATAL_ERROR "web build: no ${pattern} in BOLDRAY_WEB_SOURCES (${BOLDRAY_WEB_SOURCES}); "
                        "scripts/web.sh fetches it with apt-get source")
  endif()
  list(GET found 0 dir)
  set(${var} ${dir} PARENT_SCOPE)
endfunction()
boldray_web_source(zlib_dir "zlib-*")
boldray_web_source(deflate_dir "libdeflate-*")
boldray_web_source(hwy_dir "highway-*")
boldray_web_source(png_dir "libpng1.6-*")

# Third-party C code: built as it is, without the project's warnings.
set(zlib_sources adler32 compress crc32 deflate gzclose gzlib gzread gzwrite infback inffast inflate
                 inftrees trees uncompr zutil)
list(TRANSFORM zlib_sources PREPEND ${zlib_dir}/)
list(TRANSFORM zlib_sources APPEND .c)
add_library(web_zlib STATIC ${zlib_sources})
target_include_directories(web_zlib SYSTEM PUBLIC ${zlib_dir})
target_compile_definitions(web_zlib PRIVATE HAVE_UNISTD_H)
add_library(ZLIB::ZLIB ALIAS web_zlib)

file(GLOB deflate_sources ${deflate_dir}/lib/*.c)
add_library(web_deflate STATIC ${deflate_sources})
target_include_directories(web_deflate SYSTEM PUBLIC ${deflate_dir})
add_library(PkgConfig::deflate ALIAS web_deflate)

set(png_config ${CMAKE_BINARY_DIR}/web-include/png)
configure_file(${png_dir}/scripts/pnglibconf.h.prebuilt ${png_config}/pnglibconf.h COPYONLY)
set(png_sources png pngerror pngget pngmem pngpread pngread pngrio pngrtran pngrutil pngset pngtrans
                pngwio pngwrite pngwtran pngwutil)
list(TRANSFORM png_sources PREPEND ${png_dir}/)
list(TRANSFORM png_sources APPEND .c)
add_library(web_png STATIC ${png_sources})
target_include_directories(web_png SYSTEM PUBLIC ${png_dir} ${png_config})
target_link_libraries(web_png PRIVATE web_zlib)
add_library(PNG::PNG ALIAS web_png)

# Highway: its headers and the target selection that HWY_DYNAMIC_DISPATCH asks (WASM SIMD128).
add_library(web_hwy STATIC ${hwy_dir}/hwy/targets.cc)
target_include_directories(web_hwy SYSTEM PUBLIC ${hwy_dir})
add_library(hwy::hwy ALIAS web_hwy)

# Header-only libraries: their folders alone, not all of /usr/include (glibc's headers there
# would shadow Emscripten's).
set(header_links ${CMAKE_BINARY_DIR}/web-include/headers)
# Eigen's headers are under /usr/include/eigen3.
foreach(dir CLI nlohmann boost eigen3/Eigen)
  if(NOT EXISTS /usr/include/${dir})
    message(FATAL_ERROR "web build: /usr/include/${dir} is missing (scripts/install-deps.sh installs it)")
  endif()
  file(MAKE_DIRECTORY ${header_links})
  get_filename_component(name ${dir} NAME)
  file(CREATE_LINK /usr/include/${dir} ${header_links}/${name} SYMBOLIC)
endforeach()
add_library(web_headers INTERFACE)
target_include_directories(web_headers SYSTEM INTERFACE ${header_links})
add_library(CLI11::CLI11 ALIAS web_headers)
add_library(nlohmann_json::nlohmann_json ALIAS web_headers)
add_library(Eigen3::Eigen ALIAS web_headers)
add_library(Boost::headers ALIAS web_headers)


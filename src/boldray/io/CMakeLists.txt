add_library(boldray_io STATIC file_bytes.cpp gzip_index.cpp nifti_header.cpp nifti_reader.cpp nifti_transform.cpp nifti_writer.cpp png.cpp)
add_library(boldray::io ALIAS boldray_io)
target_link_libraries(boldray_io PUBLIC boldray::util PRIVATE ZLIB::ZLIB PNG::PNG PkgConfig::deflate boldray::warnings)

# libFuzzer targets, one per parser of untrusted input (clang only; see scripts/fuzz.sh).
function(boldray_add_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE boldray::warnings)
endfunction()

boldray_add_fuzzer(nifti_fuzzer)  # header, extensions, conversion, gzip and pairs via a file
target_link_libraries(nifti_fuzzer PRIVATE boldray::io)
boldray_add_fuzzer(events_fuzzer)  # BIDS events.tsv
target_link_libraries(events_fuzzer PRIVATE boldray::volume)
boldray_add_fuzzer(colormap_fuzzer)  # colour-map JSON
target_link_libraries(colormap_fuzzer PRIVATE boldray::appearance)
boldray_add_fuzzer(scene_fuzzer)  # scene files (--scene)
target_link_libraries(scene_fuzzer PRIVATE boldray::frontend boldray::engine CLI11::CLI11
                                           nlohmann_json::nlohmann_json)
# The viewer's script parser, with the verb table of its window-free part.
boldray_add_fuzzer(script_fuzzer)
target_link_libraries(script_fuzzer PRIVATE boldray::viewer_core)

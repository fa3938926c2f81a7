# One folder = one layer = one target; each links only the layers below it.
add_subdirectory(util)
add_subdirectory(io)
add_subdirectory(volume)
add_subdirectory(appearance)
add_subdirectory(render)
add_subdirectory(backends/cpu)
add_subdirectory(engine)

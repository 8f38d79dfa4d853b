find_package(Threads REQUIRED)
add_subdirectory(simulator)
add_subdirectory(renderer)
add_subdirectory(interchange)

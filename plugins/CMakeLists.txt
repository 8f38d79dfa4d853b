# The plugins, in the order of the data flow: file interchange (runtime only), the virtual
# rig (which can measure a ray file), the photon-mapping renderer.
add_subdirectory(interchange)
add_subdirectory(simulator)
add_subdirectory(renderer)

find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(nearfield_test_main STATIC test_main.cpp)
target_link_libraries(nearfield_test_main PUBLIC Catch2::Catch2)

# One executable per library, its tests mirroring the library's headers.
add_executable(test_sdk
    sdk/test_bspline.cpp
    sdk/test_gram.cpp
    sdk/test_dual.cpp)
target_link_libraries(test_sdk PRIVATE nearfield::sdk nearfield_test_main)
nearfield_warnings(test_sdk)
catch_discover_tests(test_sdk)

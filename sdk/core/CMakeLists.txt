# The core every library builds on: errors, the atomic writer, threads (a settable count),
# progress reports to a handler, cancellation, text, input and output files, UTC time. System libraries only.
nearfield_library(core SOURCES
    src/error.cpp
    src/cancel.cpp
    src/atomic_file.cpp
    src/parallel.cpp
    src/progress.cpp
    src/text_file.cpp
    src/input_file.cpp
    src/size_limit.cpp
    src/output_file.cpp
    src/utc_time.cpp)
target_link_libraries(nearfield_core PUBLIC Threads::Threads)

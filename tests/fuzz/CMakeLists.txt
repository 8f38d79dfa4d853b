# libFuzzer harnesses: configure with clang and -DNEARFIELD_FUZZ=ON (scripts/fuzz does).
add_executable(fuzz_nfl_reader fuzz_nfl_reader.cpp)
target_link_libraries(fuzz_nfl_reader PRIVATE nearfield::format)
target_link_options(fuzz_nfl_reader PRIVATE -fsanitize=fuzzer)

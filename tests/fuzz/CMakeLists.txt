# libFuzzer harnesses: configure with clang and -DNEARFIELD_FUZZ=ON (scripts/fuzz does).
# One per reader of outside data; scripts/fuzz runs each from its seed corpus.
function(nearfield_fuzzer name)
    add_executable(${name} ${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

nearfield_fuzzer(fuzz_nfl_reader nearfield::format)
nearfield_fuzzer(fuzz_tm25_reader nearfield::interchange)
nearfield_fuzzer(fuzz_ies_reader nearfield::interchange)
nearfield_fuzzer(fuzz_ldt_reader nearfield::interchange)
nearfield_fuzzer(fuzz_manifest_reader nearfield::converter)
nearfield_fuzzer(fuzz_gltf_scene nearfield::renderer)

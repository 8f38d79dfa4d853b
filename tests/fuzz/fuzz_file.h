#pragma once
// Shared by the path-based reader harnesses: the readers take a file name (they stat it,
// refuse devices and FIFOs, and check sizes against it), so each input is written to one
// scratch file per fuzzing process and read from there.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace nearfield_fuzz {

// The scratch file for this process, with the extension the reader dispatches on.
inline std::string write_input(const std::uint8_t* data, std::size_t size, const char* extension) {
    const char* dir = std::getenv("TMPDIR");
    const std::string path = std::string(dir && *dir ? dir : "/tmp") + "/nearfield-fuzz-" +
                             std::to_string(long(::getpid())) + extension;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();  // the harness's own failure, not the reader's
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

}  // namespace nearfield_fuzz

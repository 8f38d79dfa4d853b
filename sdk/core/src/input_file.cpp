#include "nearfield/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "nearfield/error.h"

namespace nearfield {

void check_path(const std::string& path, const std::string& what) {
    // The system's calls would say "No such file or directory" of no file at all.
    if (path.empty()) throw InvalidArgument(what, "a path", "an empty one");
    const std::size_t nul = path.find('\0');
    if (nul != std::string::npos)
        throw InvalidArgument(
            what, "a path without NUL bytes",
            "'" + printable_text(path) + "' (a NUL byte at position " + std::to_string(nul) + ")");
}

std::uint64_t input_file_size(const std::string& path, const std::string& what,
                              std::uint64_t max_bytes) {
    check_path(path, what);
    struct stat st;
    if (::stat(path.c_str(), &st) != 0)
        throw Error("cannot open " + what + ": " + std::strerror(errno), path);
    if (!S_ISREG(st.st_mode))
        throw Error("the " + what + " is not a regular file", path, "file", "a regular file",
                    "a device, FIFO or folder");
    const std::uint64_t size = std::uint64_t(st.st_size);
    if (size > max_bytes)
        throw Error("the " + what + " is too large", path, "file",
                    "at most " + std::to_string(max_bytes) + " bytes",
                    std::to_string(size) + " bytes");
    return size;
}

std::string read_input_file(const std::string& path, const std::string& what,
                            std::uint64_t max_bytes) {
    const std::uint64_t size = input_file_size(path, what, max_bytes);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open " + what + ": " + std::strerror(errno), path);
    std::string text(std::size_t(size), '\0');
    in.read(text.data(), std::streamsize(size));
    // A file that shrank between stat and read is read as far as it goes.
    text.resize(std::size_t(in.gcount()));
    return text;
}

}  // namespace nearfield

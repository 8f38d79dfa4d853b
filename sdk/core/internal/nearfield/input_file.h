#pragma once
/// \file input_file.h
/// Opening a file that came from outside (a manifest, an IES or EULUMDAT table, a ray file,
/// a scene): the one rule every reader of the project follows before it reads a byte. Only
/// regular files (a FIFO or /dev/stdin would block, /dev/zero never end), of a size checked
/// against the reader's limit before anything is allocated for them.

#include <cstdint>
#include <string>

namespace nearfield {

/// Throws InvalidArgument naming `what` (the argument: "IES file", "the output") when `path`
/// is empty (the system would report "No such file or directory" of no name) or holds a NUL
/// byte: the system's calls would read the name only up to it and open another file than
/// the one given (a Python str may hold one; a command line cannot). Every reader and writer
/// checks its paths with it.
void check_path(const std::string& path, const std::string& what);

/// The size in bytes of `path` after checking that it exists, is a regular file and holds
/// at most `max_bytes`. `what` names the file's kind in messages ("IES file"). Throws Error
/// naming the file, what it is and what was expected.
std::uint64_t input_file_size(const std::string& path, const std::string& what,
                              std::uint64_t max_bytes);

/// The whole content of `path` under the same checks (one allocation, of the file's size).
std::string read_input_file(const std::string& path, const std::string& what,
                            std::uint64_t max_bytes);

}  // namespace nearfield

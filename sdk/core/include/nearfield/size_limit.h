#pragma once
/// \file size_limit.h
/// How large one array of nearfield may be, whether a file declares it (the readers'
/// ReadLimits) or a caller's request sizes it (an image's pixels, an intensity grid, a ray
/// set): the size is computed, overflow-safe, and checked before anything is allocated, so
/// an impossible request is an error naming the option, never a bare std::bad_alloc.

#include <cstdint>
#include <string>

namespace nearfield {

/// The most bytes one array may take: 16 GiB (ReadLimits::max_bytes, the readers' limit).
inline constexpr std::uint64_t kMaxArrayBytes = 16ull << 30;

/// The limit a request is held to: kMaxArrayBytes, or the machine's physical memory if less
/// (more can never be allocated and touched).
std::uint64_t array_byte_limit();

/// Throws InvalidArgument naming `field` when `count` items of `bytes_each` bytes overflow
/// 64 bits or exceed array_byte_limit(): expected "at most L bytes", found the count and
/// the bytes it would need. `count` says what is counted in messages ("pixels").
void check_array_size(const std::string& field, std::uint64_t count, std::uint64_t bytes_each,
                      const std::string& count_of);

}  // namespace nearfield

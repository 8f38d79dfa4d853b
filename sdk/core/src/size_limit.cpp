#include "nearfield/size_limit.h"

#include <unistd.h>

#include <algorithm>

#include "nearfield/error.h"

namespace nearfield {

std::uint64_t array_byte_limit() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return kMaxArrayBytes;
    const std::uint64_t p = std::uint64_t(pages), s = std::uint64_t(page);
    return p > kMaxArrayBytes / s ? kMaxArrayBytes : std::min(kMaxArrayBytes, p * s);
}

void check_array_size(const std::string& field, std::uint64_t count, std::uint64_t bytes_each,
                      const std::string& count_of) {
    const std::uint64_t limit = array_byte_limit();
    const bool overflows = bytes_each != 0 && count > UINT64_MAX / bytes_each;
    if (!overflows && count * bytes_each <= limit) return;
    const std::string need =
        overflows ? "more than 2^64 bytes" : std::to_string(count * bytes_each) + " bytes";
    throw InvalidArgument(field,
                          "a request of at most " + std::to_string(limit) +
                              " bytes (the limit of one array: 16 GiB or the physical memory)",
                          std::to_string(count) + " " + count_of + " (" + need + ")");
}

}  // namespace nearfield

#pragma once
/// \file checksum.h
/// CRC-32C (Castagnoli polynomial 0x1EDC6F41, reflected 0x82F63B78), the checksum of the
/// .nfl coefficient data. Uses the SSE4.2 instruction when the CPU has it.

#include <cstddef>
#include <cstdint>

namespace nearfield {

/// Continue a CRC-32C over `size` bytes. Start with crc = 0; the result of one call is the
/// crc argument of the next, so data can be checksummed in pieces.
std::uint32_t crc32c(std::uint32_t crc, const void* data, std::size_t size) noexcept;

}  // namespace nearfield

#pragma once
/// \file nfl_io.h
/// Reading, validating and writing .nfl files (format/SPEC.md). Validation runs in
/// phases: magic and version, header parse, one pass per section (version, attributes,
/// configuration and geometry, bases, channels and units, sizes and limits), then the
/// pixel data (finite values), the checksum and the flux.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>

#include "nearfield/format/format_error.h"
#include "nearfield/format/header.h"
#include "nearfield/size_limit.h"

namespace nearfield {

/// Limits applied before anything is allocated. Both are settable.
struct ReadLimits {
    std::uint64_t max_coefficients = 4'000'000'000ull;  ///< counts product × channels
    std::uint64_t max_bytes = kMaxArrayBytes;           ///< decoded coefficient bytes
};

/// Read and fully validate a file. Throws FormatError naming file, field and values.
NflFile read_nfl(const std::string& path, const ReadLimits& limits = {});

/// Validate a file completely (every value, the checksum, the flux) without keeping its
/// coefficients: rows are decoded in bands of at most 16 MB, so memory stays bounded
/// whatever size the file declares (`nearfield check`). Returns the header with the
/// smallest coefficient and the abs flux ratio filled in. Throws FormatError.
NflHeader verify_nfl(const std::string& path, const ReadLimits& limits = {});

/// Read and fully validate a file as read_nfl does, without its whole mosaic in memory:
/// `on_header` gets the validated header (to allocate), then `on_rows` the coefficients
/// (stored value × scale, channels interleaved as in the mosaic, SPEC §1) of mosaic rows
/// y0 … y1 − 1, in order, in bands of at most 16 MB. The checksum, flux and sign checks
/// come after the last band: a FormatError then means the rows handed over are of a bad
/// file, and the receiver must discard them. A file that decodes to far more than its size
/// is verified completely before `on_header` is called (as read_nfl does before it
/// allocates). Returns the header with the smallest coefficient and the abs flux ratio.
/// InvalidArgument for an empty receiver.
NflHeader read_nfl_rows(
    const std::string& path, const std::function<void(const NflHeader&)>& on_header,
    const std::function<void(const float*, std::int64_t, std::int64_t)>& on_rows,
    const ReadLimits& limits = {});

/// Read and validate only the header (no pixel data, no checksum).
NflHeader read_nfl_header(const std::string& path, const ReadLimits& limits = {});

/// Full validation of a file in memory; `name` is used in messages. The one entry point
/// shared by `nearfield check` and the fuzzer. Throws FormatError.
NflFile check_nfl_bytes(const void* data, std::size_t size, const std::string& name,
                        const ReadLimits& limits = {});

/// Validate a header on its own (the passes that need no file): used by the writer so a
/// file it writes always reads back. Throws FormatError with `name` as the file.
void validate_header(const NflHeader& header, const std::string& name,
                     const ReadLimits& limits = {});

/// Options of write_nfl.
struct WriteOptions {
    int threads = 0;  ///< OpenEXR threads for compression; 0 = hardware concurrency
    /// fsync the file and its directory before and after the rename, so the new content
    /// survives a power cut. Off only for scratch files; the rename stays atomic either way.
    bool durable = true;
    /// Test hook: called with the running byte count after each write; a throw from it
    /// aborts the write the way a full disk would.
    std::function<void(std::uint64_t bytes_written)> on_write;
};

/// Write atomically: a temporary file in the same directory, flushed and fsynced, then
/// renamed over `path`, so `path` holds either its previous content or the complete new
/// file. Computes flux, scale (half), checksum and creation time into the written header;
/// returns that header. Throws FormatError (Io on a failed write; the temporary is removed).
NflHeader write_nfl(const std::string& path, const NflHeader& header,
                    const NflCoefficients& coefficients, const WriteOptions& options = {});

}  // namespace nearfield

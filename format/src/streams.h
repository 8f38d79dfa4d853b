#pragma once
// Private OpenEXR streams: bytes in memory (check_nfl_bytes, fuzzer) and a file written
// through a descriptor we can fsync (atomic writer).
#include <OpenEXR/ImfIO.h>

#include <cstdint>
#include <functional>
#include <string>

namespace nearfield::detail {

class MemoryIStream : public Imf::IStream {
  public:
    MemoryIStream(const void* data, std::size_t size, const std::string& name);
    bool read(char c[], int n) override;
    uint64_t tellg() override { return m_pos; }
    void seekg(uint64_t pos) override { m_pos = pos; }

  private:
    const char* m_data;
    std::size_t m_size;
    uint64_t m_pos = 0;
};

/// Writes to a file descriptor; records any failure so a failure inside OpenEXR's
/// destructor (which swallows exceptions) is still seen.
class FdOStream : public Imf::OStream {
  public:
    FdOStream(int fd, const std::string& name, std::function<void(std::uint64_t)> on_write);
    void write(const char c[], int n) override;
    uint64_t tellp() override { return m_pos; }
    void seekp(uint64_t pos) override;
    bool failed() const noexcept { return m_failed; }
    const std::string& failure() const noexcept { return m_failure; }

  private:
    int m_fd;
    uint64_t m_pos = 0;
    uint64_t m_written = 0;
    bool m_failed = false;
    std::string m_failure;
    std::function<void(std::uint64_t)> m_on_write;
};

}  // namespace nearfield::detail

#include "streams.h"

#include <Iex.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace nearfield::detail {

MemoryIStream::MemoryIStream(const void* data, std::size_t size, const std::string& name)
    : Imf::IStream(name.c_str()), m_data(static_cast<const char*>(data)), m_size(size) {}

bool MemoryIStream::read(char c[], int n) {
    if (n < 0 || m_pos > m_size || std::uint64_t(n) > m_size - m_pos)
        throw IEX_NAMESPACE::InputExc("unexpected end of file");
    std::memcpy(c, m_data + m_pos, std::size_t(n));
    m_pos += std::uint64_t(n);
    return m_pos < m_size;
}

FdOStream::FdOStream(int fd, const std::string& name, std::function<void(std::uint64_t)> on_write)
    : Imf::OStream(name.c_str()), m_fd(fd), m_on_write(std::move(on_write)) {}

void FdOStream::write(const char c[], int n) {
    try {
        if (m_failed) throw IEX_NAMESPACE::IoExc(m_failure);
        std::size_t left = std::size_t(n);
        while (left > 0) {
            const ssize_t w = ::pwrite(m_fd, c, left, off_t(m_pos));
            if (w < 0) {
                if (errno == EINTR) continue;
                throw IEX_NAMESPACE::IoExc(std::string("write failed: ") + std::strerror(errno));
            }
            c += w;
            left -= std::size_t(w);
            m_pos += std::uint64_t(w);
            m_written += std::uint64_t(w);
        }
        if (m_on_write) m_on_write(m_written);
    } catch (const std::exception& e) {
        m_failed = true;
        m_failure = e.what();
        throw;
    }
}

void FdOStream::seekp(uint64_t pos) { m_pos = pos; }

}  // namespace nearfield::detail

#include "atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "nearfield/error.h"

namespace nearfield::detail {

std::string unique_temp_name(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const auto slash = path.find_last_of('/'), dot = path.find_last_of('.');
    const std::string ext = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                                ? path.substr(dot)
                                : "";
    return path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext;
}

void commit_file(const std::string& tmp, const std::string& path) {
    auto fail = [&](const std::string& why) {
        std::remove(tmp.c_str());
        throw Error(why + ", previous file left unchanged", path);
    };
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) fail(std::string("cannot reopen the temporary file: ") + std::strerror(errno));
    const bool synced = ::fsync(fd) == 0;
    const int err = errno;
    ::close(fd);
    if (!synced) fail(std::string("fsync failed: ") + std::strerror(err));
    if (std::rename(tmp.c_str(), path.c_str()) != 0)
        fail(std::string("cannot rename into place: ") + std::strerror(errno));
    const auto slash = path.find_last_of('/');
    const std::string dir =
        slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
        ::fsync(dfd);
        ::close(dfd);
    }
}

void write_image_file(const std::string& path, const OIIO::ImageSpec& spec, OIIO::TypeDesc type,
                      const void* pixels) {
    const std::string tmp = unique_temp_name(path);
    auto out = OIIO::ImageOutput::create(tmp);
    if (!out) throw Error("cannot create an image writer for this file type", path);
    if (!out->open(tmp, spec) || !out->write_image(type, pixels) || !out->close()) {
        const std::string why = out->geterror();
        std::remove(tmp.c_str());
        throw Error("cannot write image: " + why, path);
    }
    commit_file(tmp, path);
}

}  // namespace nearfield::detail

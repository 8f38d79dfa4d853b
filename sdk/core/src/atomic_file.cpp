#include "nearfield/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "nearfield/error.h"
#include "nearfield/output_file.h"

namespace nearfield::detail {

namespace {

std::string parent_folder(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

std::string sync_file(const std::string& tmp) {
    const int fd = ::open(tmp.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::string("cannot reopen the temporary file: ") + std::strerror(errno);
    const bool synced = ::fsync(fd) == 0;
    const int err = errno;
    ::close(fd);
    return synced ? std::string() : std::string("fsync failed: ") + std::strerror(err);
}

}  // namespace

std::string unique_temp_name(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const std::string target = output_target(path);
    const auto slash = path.find_last_of('/'), dot = path.find_last_of('.');
    const std::string ext = dot != std::string::npos && (slash == std::string::npos || dot > slash)
                                ? path.substr(dot)
                                : "";
    return target + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext;
}

std::string try_commit_file(const std::string& tmp, const std::string& path, bool durable) {
    std::string target;
    try {
        target = output_target(path);
    } catch (...) {
        std::remove(tmp.c_str());
        throw;
    }
    std::string why = durable ? sync_file(tmp) : std::string();
    if (why.empty() && std::rename(tmp.c_str(), target.c_str()) != 0)
        why = std::string("cannot rename into place: ") + std::strerror(errno);
    if (!why.empty()) {
        std::remove(tmp.c_str());
        return why;
    }
    if (durable) {
        const int dfd = ::open(parent_folder(target).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
        if (dfd >= 0) {
            ::fsync(dfd);
            ::close(dfd);
        }
    }
    return {};
}

void commit_file(const std::string& tmp, const std::string& path, bool durable) {
    const std::string why = try_commit_file(tmp, path, durable);
    if (!why.empty()) throw Error(why + ", previous file left unchanged", path);
}

}  // namespace nearfield::detail

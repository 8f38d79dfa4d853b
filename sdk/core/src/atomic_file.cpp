#include "nearfield/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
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

std::string move_into_place(const std::string& tmp, const std::string& target) {
    const auto changed = [&](mode_t mode) {
        return OutputError(
            "the output became " + file_kind(mode) + " while it was written, and is left as it is",
            target, "a regular file or a new file", file_kind(mode));
    };
    // A few tries: each lost race (a file appearing or vanishing at `target` between the
    // look and the move) is looked at again.
    for (int attempt = 0; attempt < 8; ++attempt) {
        struct stat st;
        if (::lstat(target.c_str(), &st) != 0) {
            // Nothing there: created only if still nothing is there.
            if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) == 0)
                return {};
            if (errno == EEXIST) continue;
            if (errno != EINVAL && errno != ENOSYS)
                return std::string("cannot rename into place: ") + std::strerror(errno);
            break;  // the filesystem has no RENAME_NOREPLACE
        }
        if (!S_ISREG(st.st_mode)) {
            std::remove(tmp.c_str());
            throw changed(st.st_mode);
        }
        // A regular file: swapped with the temporary in one step, and what came out looked
        // at before it is removed. Something other than a regular file that took its place
        // after the look is swapped back, unchanged.
        if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) == 0) {
            struct stat old;
            if (::lstat(tmp.c_str(), &old) == 0 && !S_ISREG(old.st_mode)) {
                const bool back = ::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, target.c_str(),
                                              RENAME_EXCHANGE) == 0;
                if (back) std::remove(tmp.c_str());
                OutputError e = changed(old.st_mode);
                if (!back)
                    throw OutputError(std::string(e.what()) +
                                          "; it could not be swapped back and "
                                          "is now at " +
                                          tmp,
                                      target, "a regular file or a new file",
                                      file_kind(old.st_mode));
                throw e;
            }
            std::remove(tmp.c_str());
            return {};
        }
        if (errno == ENOENT) continue;
        if (errno != EINVAL && errno != ENOSYS)
            return std::string("cannot rename into place: ") + std::strerror(errno);
        break;  // the filesystem has no RENAME_EXCHANGE
    }
    // A filesystem without the flags (or a target that kept changing): the plain rename,
    // after output_target's look.
    if (std::rename(tmp.c_str(), target.c_str()) != 0)
        return std::string("cannot rename into place: ") + std::strerror(errno);
    return {};
}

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
    if (why.empty()) why = move_into_place(tmp, target);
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

#include "nearfield/output_file.h"

#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "nearfield/atomic_file.h"
#include "nearfield/input_file.h"

namespace nearfield {

namespace {

// Linux's own limit on the links of one path (MAXSYMLINKS).
constexpr int kMaxLinks = 40;

std::string folder_of(const std::string& path) {
    const auto slash = path.find_last_of('/');
    return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

// `path` (which `what` names in messages) followed through its symbolic links.
std::string target_of(const std::string& path, const std::string& what) {
    check_path(path, what);
    std::string cur = path;
    for (int links = 0; links <= kMaxLinks; ++links) {
        struct stat st;
        // Not there (or not reachable): a new file, whose folder's problems the writer
        // reports when it creates it.
        if (::lstat(cur.c_str(), &st) != 0) return cur;
        if (S_ISREG(st.st_mode)) return cur;
        if (!S_ISLNK(st.st_mode))
            throw OutputError(
                what + " is not a regular file, and is never replaced", path,
                "a regular file or a new file",
                detail::file_kind(st.st_mode) +
                    (cur == path ? std::string() : " '" + cur + "' (the link's target)"));
        std::string to(std::size_t(st.st_size > 0 ? st.st_size : PATH_MAX) + 1, '\0');
        const ssize_t n = ::readlink(cur.c_str(), to.data(), to.size());
        if (n < 0 || std::size_t(n) >= to.size()) return cur;  // changed under us: as found
        to.resize(std::size_t(n));
        cur = (!to.empty() && to[0] == '/') ? to : folder_of(cur) + "/" + to;
    }
    throw OutputError(what + " is a chain of symbolic links too long to follow", path,
                      "at most " + std::to_string(kMaxLinks) + " links", "more, or a loop");
}

// The absolute path with `.`, `..` and the links of its existing folders resolved: the
// deepest existing prefix through realpath, the rest (not yet created) lexically.
std::string normalised(const std::string& path) {
    std::string abs = path;
    if (abs.empty() || abs[0] != '/') {
        std::unique_ptr<char, decltype(&std::free)> cwd(::getcwd(nullptr, 0), &std::free);
        abs = std::string(cwd ? cwd.get() : ".") + "/" + path;
    }
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < abs.size();) {
        const std::size_t j = std::min(abs.find('/', i), abs.size());
        if (j > i) parts.push_back(abs.substr(i, j - i));
        i = j + 1;
    }
    for (std::size_t k = parts.size() + 1; k-- > 0;) {
        std::string prefix;
        for (std::size_t i = 0; i < k; ++i) prefix += "/" + parts[i];
        if (prefix.empty()) prefix = "/";
        std::unique_ptr<char, decltype(&std::free)> real(::realpath(prefix.c_str(), nullptr),
                                                         &std::free);
        if (!real) continue;
        std::vector<std::string> out;
        const std::string base = real.get();
        for (std::size_t i = 1; i < base.size();) {
            const std::size_t j = std::min(base.find('/', i), base.size());
            out.push_back(base.substr(i, j - i));
            i = j + 1;
        }
        for (std::size_t i = k; i < parts.size(); ++i) {
            if (parts[i] == ".") continue;
            if (parts[i] == "..") {
                if (!out.empty()) out.pop_back();
                continue;
            }
            out.push_back(parts[i]);
        }
        std::string joined;
        for (const auto& p : out) joined += "/" + p;
        return joined.empty() ? "/" : joined;
    }
    return abs;  // not reached: "/" always resolves
}

// What two paths are compared by: device and inode when the file exists, else its
// normalised path.
struct Identity {
    bool exists = false;
    dev_t dev = 0;
    ino_t ino = 0;
    std::string path;
    bool same_as(const Identity& o) const {
        if (exists != o.exists) return false;
        return exists ? dev == o.dev && ino == o.ino : path == o.path;
    }
};

Identity identity(const std::string& path) {
    Identity id;
    struct stat st;
    if (::stat(path.c_str(), &st) == 0) {
        id.exists = true;
        id.dev = st.st_dev;
        id.ino = st.st_ino;
    } else {
        id.path = normalised(path);
    }
    return id;
}

}  // namespace

std::string output_target(const std::string& path) { return target_of(path, "the output"); }

void check_header_text(const std::string& field, const std::string& text) {
    for (std::size_t i = 0; i < text.size(); ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c < 0x20 || c == 0x7f)
            throw InvalidArgument(
                field,
                "text without control characters (it is written into the "
                "file's header)",
                "character code " + std::to_string(int(c)) + " at position " + std::to_string(i));
    }
}

OutputPlan& OutputPlan::input(const std::string& path, const std::string& what) {
    if (!path.empty()) m_inputs.push_back({path, what});
    return *this;
}

OutputPlan& OutputPlan::output(const std::string& path, const std::string& what) {
    if (!path.empty()) m_outputs.push_back({path, what});
    return *this;
}

void OutputPlan::check() const {
    std::vector<Identity> in, out;
    for (const Entry& e : m_inputs) {
        check_path(e.path, e.what);
        in.push_back(identity(e.path));
    }
    for (const Entry& e : m_outputs) out.push_back(identity(target_of(e.path, e.what)));
    for (std::size_t o = 0; o < out.size(); ++o) {
        const Entry& eo = m_outputs[o];
        for (std::size_t i = 0; i < in.size(); ++i)
            if (out[o].same_as(in[i]))
                throw OutputError(eo.what + " would replace one of the inputs", eo.path,
                                  "an output that is none of the inputs",
                                  m_inputs[i].what + " '" + m_inputs[i].path + "', the same file");
        for (std::size_t p = 0; p < o; ++p)
            if (out[o].same_as(out[p]))
                throw OutputError(
                    m_outputs[p].what + " and " + eo.what + " are one file", eo.path,
                    "a distinct file for each output",
                    "'" + m_outputs[p].path + "' and '" + eo.path + "', the same file");
    }
}

OutputFolder::OutputFolder(const std::string& path) {
    check_path(path, "the output folder");
    try {
        for (std::size_t i = 1; i <= path.size(); ++i) {
            if (i < path.size() && path[i] != '/') continue;
            const std::string part = path.substr(0, i);
            struct stat st;
            if (::stat(part.c_str(), &st) == 0) {
                if (!S_ISDIR(st.st_mode))
                    throw OutputError(
                        "the output folder cannot be made: '" + part + "' is not a folder", path,
                        "a folder or a new path", detail::file_kind(st.st_mode));
                continue;
            }
            if (::mkdir(part.c_str(), 0755) == 0) {
                m_made.push_back(part);
            } else if (errno != EEXIST) {
                throw OutputError("the output folder cannot be made", path,
                                  "a folder we may create",
                                  "'" + part + "': " + std::strerror(errno));
            }
        }
    } catch (...) {
        remove_empty();
        throw;
    }
}

OutputFolder::~OutputFolder() { remove_empty(); }

void OutputFolder::remove_empty() {
    // Innermost first; rmdir removes only an empty folder.
    for (auto it = m_made.rbegin(); it != m_made.rend(); ++it) ::rmdir(it->c_str());
    m_made.clear();
}

namespace detail {

std::string file_kind(unsigned mode) {
    if (S_ISREG(mode)) return "a regular file";
    if (S_ISDIR(mode)) return "a folder";
    if (S_ISFIFO(mode)) return "a FIFO";
    if (S_ISCHR(mode)) return "a character device";
    if (S_ISBLK(mode)) return "a block device";
    if (S_ISSOCK(mode)) return "a socket";
    if (S_ISLNK(mode)) return "a symbolic link";
    return "a file of another kind";
}

}  // namespace detail

}  // namespace nearfield

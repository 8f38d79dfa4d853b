#pragma once
// Test support: a luminaire's light field through the whole chain — the small-preset
// virtual acquisition (planar or cylindrical rig), the exact conversion, the loaded file —
// in the test build folder.
//
// The small-preset chain of one luminaire is made once per build and shared by every test
// process (ctest runs each test case in its own process, two at a time): the first to ask
// simulates and converts under an exclusive lock; the others wait on the lock and load the
// result. The simulation is deterministic (same seed, same images, bit for bit: a test
// asserts it), so a shared copy is the same data each test would have made. The folder's
// name is a digest of the luminaire's description, the rig and the modification times and
// sizes of the libraries that make the chain (NEARFIELD_CHAIN_LIBRARIES): a rebuilt library
// gives a new folder, never a stale result.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/error.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/cylindrical_rig.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

namespace nearfield_test {

inline nearfield::LightField converted(const nearfield::Luminaire& lum, const std::string& name,
                                       const nearfield::PlanarRigSettings& rig) {
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/" + name;
    nearfield::simulate_planar(lum, rig, dir);
    nearfield::convert_acquisition(dir + "/manifest.json", dir + "/lf.nfl");
    return nearfield::LightField::load(dir + "/lf.nfl");
}

namespace detail {

inline std::uint64_t fnv1a(const std::string& s, std::uint64_t h = 1469598103934665603ull) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

// What identifies the chain's output: the luminaire, the rig, and the libraries' builds.
inline std::string chain_key(const nearfield::Luminaire& lum, const char* rig) {
    std::ostringstream id;
    // "facts 2": report.txt's fields (a copy written with fewer is another folder).
    id << lum.describe_json() << '|' << rig << "|facts 2";
    std::istringstream libs(NEARFIELD_CHAIN_LIBRARIES);
    for (std::string path; std::getline(libs, path, '|');) {
        struct stat st {};
        if (::stat(path.c_str(), &st) != 0)
            throw nearfield::Error("a library of the chain is missing", path, "stat");
        id << '|' << path << ':' << st.st_size << ':' << st.st_mtim.tv_sec << '.'
           << st.st_mtim.tv_nsec;
    }
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)fnv1a(id.str()));
    return hex;
}

// Holds an exclusive flock(2) on a file for its lifetime.
class FileLock {
  public:
    explicit FileLock(const std::string& path)
        : m_fd(::open(path.c_str(), O_CREAT | O_RDWR, 0644)) {
        if (m_fd < 0 || ::flock(m_fd, LOCK_EX) != 0)
            throw nearfield::Error("cannot lock the shared acquisition", path, "flock");
    }
    ~FileLock() { ::close(m_fd); }  // closing releases the lock
    FileLock(const FileLock&) = delete;
    FileLock& operator=(const FileLock&) = delete;

  private:
    int m_fd;
};

// Under ThreadSanitizer (scripts/test --tsan) the [threads] tests need a light field, not
// the small preset's accuracy: a tenth of its rays (4·10⁶) — the instrumented simulation of
// 4·10⁷ took ~100 s of the TSan run, with three tests waiting on its lock. The accuracy
// those tests check against closed forms holds with margin at this noise (the far-field
// table's 2% on I0 cos γ: 0.41% measured at 4·10⁷ rays, ~1.3% expected at 4·10⁶).
#if defined(__SANITIZE_THREAD__)
constexpr std::uint64_t tsan_ray_divisor = 10;
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
constexpr std::uint64_t tsan_ray_divisor = 10;
#else
constexpr std::uint64_t tsan_ray_divisor = 1;
#endif
#else
constexpr std::uint64_t tsan_ray_divisor = 1;
#endif

inline bool exists(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

}  // namespace detail

/// The folder of `lum`'s small-preset acquisition (manifest.json, the images) and its exact
/// conversion (lf.nfl), made once per build (see above). `report`, when given, receives the
/// conversion's images, flux, round-trip residual and negative fraction (the fields a cached
/// copy keeps).
inline std::string shared_acquisition(const nearfield::Luminaire& lum, bool cylindrical = false,
                                      nearfield::ConvertReport* report = nullptr) {
    const std::string root = std::string(NEARFIELD_BINARY_DIR) + "/shared-acquisitions";
    ::mkdir(root.c_str(), 0755);
    const std::string dir =
        root + "/" + detail::chain_key(lum, cylindrical ? "cylindrical small" : "planar small");
    const detail::FileLock lock(dir + ".lock");
    const std::string nfl = dir + "/lf.nfl", facts = dir + "/report.txt";
    if (!detail::exists(nfl) || !detail::exists(facts)) {
        if (cylindrical) {
            auto rig = nearfield::cylindrical_preset("small", lum);
            rig.rays /= detail::tsan_ray_divisor;
            nearfield::simulate_cylindrical(lum, rig, dir);
        } else {
            auto rig = nearfield::planar_preset("small", lum);
            rig.rays /= detail::tsan_ray_divisor;
            nearfield::simulate_planar(lum, rig, dir);
        }
        const nearfield::ConvertReport r =
            nearfield::convert_acquisition(dir + "/manifest.json", nfl);
        // Written last, under the lock: its presence says the folder is complete.
        std::ofstream(facts + ".tmp") << r.images << ' ' << std::hexfloat << r.flux << ' '
                                      << r.roundtrip_residual << ' ' << r.negative_fraction << '\n';
        std::rename((facts + ".tmp").c_str(), facts.c_str());
    }
    if (report) {
        std::ifstream in(facts);
        std::string flux, residual, negative;
        in >> report->images >> flux >> residual >> negative;
        report->flux = std::strtod(flux.c_str(), nullptr);
        report->roundtrip_residual = std::strtod(residual.c_str(), nullptr);
        report->negative_fraction = std::strtod(negative.c_str(), nullptr);
    }
    return dir;
}

/// The small-preset light field of `lum` (planar rig), shared by the test processes.
inline nearfield::LightField converted(const nearfield::Luminaire& lum) {
    return nearfield::LightField::load(shared_acquisition(lum) + "/lf.nfl");
}

/// The same through the cylindrical rig's small preset.
inline nearfield::LightField converted_cylindrical(const nearfield::Luminaire& lum,
                                                   nearfield::ConvertReport* report = nullptr) {
    return nearfield::LightField::load(shared_acquisition(lum, true, report) + "/lf.nfl");
}

}  // namespace nearfield_test

#include "nearfield/manifest.h"

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "nearfield/error.h"
#include "nearfield/input_file.h"
#include "nearfield/text_file.h"

namespace nearfield {

using nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& file, const std::string& field,
                      const std::string& expected, const std::string& found) {
    throw Error("invalid manifest", file, field, expected, found);
}

const json& req(const json& j, const char* key, const std::string& file, const std::string& where) {
    if (!j.is_object() || !j.contains(key)) bad(file, where + key, "present", "missing");
    return j.at(key);
}

double num(const json& j, const std::string& file, const std::string& field, bool positive) {
    if (!j.is_number()) bad(file, field, "a number", j.dump());
    const double v = j.get<double>();
    if (!std::isfinite(v) || (positive && !(v > 0)))
        bad(file, field, positive ? "a finite number > 0" : "a finite number", j.dump());
    return v;
}

// A whole number that fits an int, checked before it is converted: 2e23 as an int was
// undefined behaviour (found by fuzz_manifest_reader). The fields' own ranges come after.
int whole(const json& j, const std::string& file, const std::string& field, bool positive) {
    const double v = num(j, file, field, positive);
    if (v != std::floor(v) || !(std::fabs(v) <= 2147483647.0))
        bad(file, field, "a whole number within ±2^31", j.dump());
    return int(v);
}

std::string str(const json& j, const std::string& file, const std::string& field) {
    if (!j.is_string()) bad(file, field, "a string", j.dump());
    return j.get<std::string>();
}

template <typename T, std::size_t N>
std::array<T, N> arr(const json& j, const std::string& file, const std::string& field,
                     bool positive) {
    if (!j.is_array() || j.size() != N)
        bad(file, field, "an array of " + std::to_string(N) + " numbers", j.dump());
    std::array<T, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
        const double v = num(j[i], file, field + "[" + std::to_string(i) + "]", positive);
        if (std::is_integral<T>::value &&
            (v != std::floor(v) || !(v >= double(std::numeric_limits<T>::min()) &&
                                     v <= double(std::numeric_limits<T>::max()))))
            bad(file, field,
                "integers within the range of " + std::string(sizeof(T) == 4 ? "32" : "64") +
                    "-bit numbers",
                j.dump());
        out[i] = T(v);
    }
    return out;
}

}  // namespace

namespace {

// What the converter allocates from a manifest, bounded before it opens an image: a 30 KB
// manifest once asked for 7.7 GB of pixel integrals. Lengths within ±1000 km (finite but
// 1e308 made NaN walls), knots of at least 1 nm, images of at most 65536 pixels a side,
// at most 2^31 coefficients per channel.
void check_limits(const Manifest& m, const std::string& path) {
    constexpr double kMaxLength = 1e6, kMinSpacing = 1e-9;
    auto length = [&](double v, const std::string& field) {
        if (!(std::fabs(v) <= kMaxLength)) bad(path, field, "within ±1e6 m", message_number(v));
    };
    length(m.filter_z_m, "geometry.filter_z_m");
    length(m.screen_z_m, "geometry.screen_z_m");
    length(m.radius_s_m, "geometry.radius_s_m");
    length(m.radius_m_m, "geometry.radius_m_m");
    for (int a = 0; a < 2; ++a) {
        const std::size_t i = std::size_t(a);
        const std::string ax = "[" + std::to_string(a) + "]";
        length(m.filter_origin_m[i], "filter.origin_m" + ax);
        length(m.screen_size_m[i], "screen.size_m" + ax);
        length(m.screen_center_m[i], "screen.center_m" + ax);
        for (const auto& [v, field] :
             {std::pair{m.filter_spacing_m[i], "filter.spacing_m"},
              std::pair{m.screen_spacing_m[i], "reconstruction.spacing_m"}})
            if (!(v >= kMinSpacing) || !(v <= kMaxLength))
                bad(path, field + ax, "1e-9 … 1e6 m", message_number(v));
        if (m.screen_pixels[i] > 65536)
            bad(path, "screen.pixels" + ax, "at most 65536", std::to_string(m.screen_pixels[i]));
        if (m.mapping == "homography" && m.camera_pixels[i] > 65536)
            bad(path, "screen.camera_pixels" + ax, "at most 65536",
                std::to_string(m.camera_pixels[i]));
        if (m.filter_grid[i] > 65536)
            bad(path, "filter.grid" + ax, "at most 65536", std::to_string(m.filter_grid[i]));
    }
    // Each image is read whole (RGB float): 2^28 pixels (3 GB) is far above any camera
    // (a 100 MP sensor is 2^26.6), and 65536 x 65536 declared by a few bytes of JSON would
    // have asked for 51 GB per reading thread.
    auto image_pixels = [&](const std::array<int, 2>& px, const char* field) {
        if (double(px[0]) * double(px[1]) > double(1u << 28))
            bad(path, field, "at most 2^28 pixels per image",
                std::to_string(px[0]) + " x " + std::to_string(px[1]));
    };
    image_pixels(m.screen_pixels, "screen.pixels");
    if (m.mapping == "homography") image_pixels(m.camera_pixels, "screen.camera_pixels");
    // The M basis the converter will fit on the screen: about size / spacing functions.
    double coefficients = double(m.filter_grid[0]) * double(m.filter_grid[1]);
    for (int a = 0; a < 2; ++a)
        coefficients *= m.screen_size_m[std::size_t(a)] / m.screen_spacing_m[std::size_t(a)] + 1;
    if (coefficients > 2147483648.0)
        bad(path, "reconstruction.spacing_m",
            "at most 2^31 coefficients (filter grid x screen / spacing on each axis)",
            message_number(coefficients));
}

}  // namespace

Manifest read_manifest(const std::string& path) {
    // A regular file of bounded size (a FIFO or /dev/zero would block or never end), read
    // whole, its nesting and its number of values checked before parsing: 10^6 nested
    // arrays overflowed the stack, and a parsed value costs 16 to 100 bytes where its text
    // may take 2, so a 30 MB array of zeros would have become 240 MB of JSON nodes. A
    // manifest of 65,536 images holds about 400,000 values.
    constexpr std::uint64_t kMaxBytes = 64u << 20;
    constexpr std::uint64_t kMaxValues = 1u << 19;
    const std::string text = read_input_file(path, "manifest", kMaxBytes);
    {
        int depth = 0, deepest = 0;
        std::uint64_t values =
            0;  // containers and scalars: every ',' ends one, every container opens one
        bool in_string = false, escaped = false;
        for (char ch : text) {
            if (in_string) {
                if (escaped)
                    escaped = false;
                else if (ch == '\\')
                    escaped = true;
                else if (ch == '"')
                    in_string = false;
            } else if (ch == '"') {
                in_string = true;
            } else if (ch == '[' || ch == '{') {
                deepest = std::max(deepest, ++depth);
                ++values;
            } else if (ch == ']' || ch == '}') {
                --depth;
            } else if (ch == ',') {
                ++values;
            }
        }
        if (deepest > 64)
            bad(path, "manifest", "JSON nested at most 64 levels deep",
                std::to_string(deepest) + " levels");
        if (values > kMaxValues)
            bad(path, "manifest", "at most " + std::to_string(kMaxValues) + " JSON values",
                "about " + std::to_string(values));
    }
    json j;
    try {
        j = json::parse(text);
    } catch (const std::exception& e) {
        throw Error(std::string("manifest is not valid JSON: ") + e.what(), path);
    }
    Manifest m;
    const auto slash = path.find_last_of('/');
    m.directory = slash == std::string::npos ? "." : path.substr(0, slash);
    m.version = whole(req(j, "version", path, ""), path, "version", true);
    if (m.version != 1) bad(path, "version", "1", std::to_string(m.version));
    const json& g = req(j, "geometry", path, "");
    m.configuration =
        str(req(g, "configuration", path, "geometry."), path, "geometry.configuration");
    if (m.configuration == "planar") {
        m.filter_z_m =
            num(req(g, "filter_z_m", path, "geometry."), path, "geometry.filter_z_m", false);
        m.screen_z_m =
            num(req(g, "screen_z_m", path, "geometry."), path, "geometry.screen_z_m", false);
        if (!(m.screen_z_m > m.filter_z_m))
            bad(path, "geometry.screen_z_m", "beyond filter_z_m = " + message_number(m.filter_z_m),
                message_number(m.screen_z_m));
    } else if (m.configuration == "cylindrical") {
        m.radius_s_m =
            num(req(g, "radius_s_m", path, "geometry."), path, "geometry.radius_s_m", true);
        m.radius_m_m =
            num(req(g, "radius_m_m", path, "geometry."), path, "geometry.radius_m_m", true);
        if (!(m.radius_m_m > m.radius_s_m))
            bad(path, "geometry.radius_m_m",
                "larger than radius_s_m = " + message_number(m.radius_s_m),
                message_number(m.radius_m_m));
    } else {
        bad(path, "geometry.configuration", "'planar' or 'cylindrical'",
            "'" + m.configuration + "'");
    }
    const json& fl = req(j, "filter", path, "");
    m.filter_degree = whole(req(fl, "degree", path, "filter."), path, "filter.degree", false);
    if (m.filter_degree < 0 || m.filter_degree > 9)
        bad(path, "filter.degree", "0…9", std::to_string(m.filter_degree));
    m.filter_spacing_m =
        arr<double, 2>(req(fl, "spacing_m", path, "filter."), path, "filter.spacing_m", true);
    m.filter_origin_m =
        arr<double, 2>(req(fl, "origin_m", path, "filter."), path, "filter.origin_m", false);
    m.filter_grid = arr<int, 2>(req(fl, "grid", path, "filter."), path, "filter.grid", true);
    if (m.configuration == "cylindrical") {
        if (fl.contains("projection"))
            m.filter_projection = str(fl["projection"], path, "filter.projection");
        if (fl.contains("position"))
            m.filter_position = str(fl["position"], path, "filter.position");
        if (m.filter_projection != "radial" && m.filter_projection != "perpendicular" &&
            m.filter_projection != "unprojected" && m.filter_projection != "curved")
            bad(path, "filter.projection", "'radial', 'perpendicular', 'unprojected' or 'curved'",
                "'" + m.filter_projection + "'");
        if (m.filter_position != "tangent" && m.filter_position != "inner")
            bad(path, "filter.position", "'tangent' or 'inner'", "'" + m.filter_position + "'");
    }
    const json& sc = req(j, "screen", path, "");
    m.screen_size_m =
        arr<double, 2>(req(sc, "size_m", path, "screen."), path, "screen.size_m", true);
    m.screen_center_m =
        arr<double, 2>(req(sc, "center_m", path, "screen."), path, "screen.center_m", false);
    m.screen_pixels = arr<int, 2>(req(sc, "pixels", path, "screen."), path, "screen.pixels", true);
    if (m.configuration == "cylindrical" && sc.contains("shape")) {
        m.screen_shape = str(sc["shape"], path, "screen.shape");
        if (m.screen_shape != "planar" && m.screen_shape != "curved")
            bad(path, "screen.shape", "'planar' or 'curved'", "'" + m.screen_shape + "'");
    }
    m.mapping = str(req(sc, "mapping", path, "screen."), path, "screen.mapping");
    if (m.mapping == "homography") {
        m.homography = arr<double, 9>(req(sc, "homography", path, "screen."), path,
                                      "screen.homography", false);
        m.camera_pixels = arr<int, 2>(req(sc, "camera_pixels", path, "screen."), path,
                                      "screen.camera_pixels", true);
        const auto& H = m.homography;
        const double det = H[0] * (H[4] * H[8] - H[5] * H[7]) - H[1] * (H[3] * H[8] - H[5] * H[6]) +
                           H[2] * (H[3] * H[7] - H[4] * H[6]);
        if (!(std::fabs(det) > 1e-300))
            bad(path, "screen.homography", "an invertible 3x3 matrix",
                "determinant " + message_number(det));
    } else if (m.mapping != "rectified") {
        bad(path, "screen.mapping", "'rectified' or 'homography'", "'" + m.mapping + "'");
    }
    const json& rc = req(j, "reconstruction", path, "");
    m.screen_degree =
        whole(req(rc, "degree", path, "reconstruction."), path, "reconstruction.degree", false);
    if (m.screen_degree < 0 || m.screen_degree > 9)
        bad(path, "reconstruction.degree", "0…9", std::to_string(m.screen_degree));
    m.screen_spacing_m = arr<double, 2>(req(rc, "spacing_m", path, "reconstruction."), path,
                                        "reconstruction.spacing_m", true);
    const json& un = req(j, "units", path, "");
    m.units = str(req(un, "quantity", path, "units."), path, "units.quantity");
    if (m.units != "radiometric" && m.units != "photometric")
        bad(path, "units.quantity", "'radiometric' or 'photometric'", "'" + m.units + "'");
    m.calibration = num(req(un, "calibration", path, "units."), path, "units.calibration", true);
    if (un.contains("saturation"))
        m.saturation = num(un["saturation"], path, "units.saturation", true);
    const json& im = req(j, "images", path, "");
    if (!im.is_array()) bad(path, "images", "an array", im.type_name());
    std::set<std::pair<int, int>> seen;
    for (std::size_t i = 0; i < im.size(); ++i) {
        const std::string where = "images[" + std::to_string(i) + "].";
        ManifestImage e;
        e.index = arr<int, 2>(req(im[i], "index", path, where), path, where + "index", false);
        if (e.index[0] < 0 || e.index[1] < 0 || e.index[0] >= m.filter_grid[0] ||
            e.index[1] >= m.filter_grid[1])
            bad(path, where + "index",
                "inside the filter grid " + std::to_string(m.filter_grid[0]) + "x" +
                    std::to_string(m.filter_grid[1]),
                im[i]["index"].dump());
        if (!seen.insert({e.index[0], e.index[1]}).second)
            bad(path, where + "index", "each grid index once",
                "a duplicate " + im[i]["index"].dump());
        e.file = str(req(im[i], "file", path, where), path, where + "file");
        e.exposure_s = num(req(im[i], "exposure_s", path, where), path, where + "exposure_s", true);
        m.images.push_back(e);
    }
    const std::size_t want = std::size_t(m.filter_grid[0]) * std::size_t(m.filter_grid[1]);
    if (m.images.size() != want) {
        std::string missing;
        for (int a = 0; a < m.filter_grid[0] && missing.size() < 60; ++a)
            for (int b = 0; b < m.filter_grid[1]; ++b)
                if (!seen.count({a, b}))
                    missing += "[" + std::to_string(a) + "," + std::to_string(b) + "] ";
        bad(path, "images", std::to_string(want) + " images (one per grid position)",
            std::to_string(m.images.size()) + (missing.empty() ? "" : ", missing " + missing));
    }
    if (j.contains("luminaire")) m.luminaire_json = j["luminaire"].dump();
    check_limits(m, path);
    return m;
}

void write_manifest(const std::string& path, const Manifest& m) {
    json j;
    j["version"] = m.version;
    if (m.configuration == "cylindrical")
        j["geometry"] = {{"configuration", m.configuration},
                         {"radius_s_m", m.radius_s_m},
                         {"radius_m_m", m.radius_m_m}};
    else
        j["geometry"] = {{"configuration", m.configuration},
                         {"filter_z_m", m.filter_z_m},
                         {"screen_z_m", m.screen_z_m}};
    j["filter"] = {{"degree", m.filter_degree},
                   {"spacing_m", m.filter_spacing_m},
                   {"origin_m", m.filter_origin_m},
                   {"grid", m.filter_grid}};
    if (m.configuration == "cylindrical") {
        j["filter"]["projection"] = m.filter_projection;
        j["filter"]["position"] = m.filter_position;
    }
    j["screen"] = {{"size_m", m.screen_size_m},
                   {"center_m", m.screen_center_m},
                   {"pixels", m.screen_pixels},
                   {"mapping", m.mapping}};
    if (m.configuration == "cylindrical") j["screen"]["shape"] = m.screen_shape;
    if (m.mapping == "homography") {
        j["screen"]["homography"] = m.homography;
        j["screen"]["camera_pixels"] = m.camera_pixels;
    }
    j["reconstruction"] = {{"degree", m.screen_degree}, {"spacing_m", m.screen_spacing_m}};
    j["units"] = {{"quantity", m.units},
                  {"calibration", m.calibration},
                  {"meaning",
                   "pixel * calibration / exposure_s = irradiance in W/m^2 (radiometric) or lx "
                   "(photometric)"}};
    if (m.saturation > 0) j["units"]["saturation"] = m.saturation;
    json im = json::array();
    for (const auto& e : m.images)
        im.push_back({{"index", e.index}, {"file", e.file}, {"exposure_s", e.exposure_s}});
    j["images"] = im;
    if (!m.luminaire_json.empty()) j["luminaire"] = json::parse(m.luminaire_json);
    write_text_file(path, [&](std::ostream& f) { f << j.dump(2) << "\n"; });
}

std::string manifest_hash(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::uint64_t h = 1469598103934665603ull;
    for (std::istreambuf_iterator<char> it(f), end; it != end; ++it) {
        h ^= std::uint8_t(*it);
        h *= 1099511628211ull;
    }
    char s[32];
    std::snprintf(s, sizeof s, "fnv1a64:%016llx", (unsigned long long)h);
    return s;
}

}  // namespace nearfield

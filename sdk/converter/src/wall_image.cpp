// Wall maps as images: the EXR a wall map is stored in, its false-colour PNG, the
// difference map, and reading a stored map back (OpenImageIO).
#include "nearfield/wall_image.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "nearfield/error.h"
#include "nearfield/image_file.h"
#include "nearfield/output_file.h"
#include "nearfield/size_limit.h"

namespace nearfield {

namespace {

// A perceptually ordered dark-to-bright palette (black, purple, red, orange, yellow,
// white), linear between stops.
void palette(double t, unsigned char rgb[3]) {
    static const double stops[6][3] = {{0, 0, 0.02},      {0.32, 0.05, 0.45}, {0.75, 0.15, 0.3},
                                       {0.97, 0.5, 0.05}, {0.99, 0.85, 0.25}, {1, 1, 0.95}};
    t = std::clamp(t, 0.0, 1.0) * 5.0;
    const int i = std::min(4, int(t));
    const double f = t - i;
    for (int c = 0; c < 3; ++c)
        rgb[c] = (unsigned char)std::lround(255.0 * ((1 - f) * stops[i][c] + f * stops[i + 1][c]));
}

void write_png(const std::string& path, int nx, int ny, const std::vector<unsigned char>& img) {
    detail::write_image_file(path, OIIO::ImageSpec(nx, ny, 3, OIIO::TypeDesc::UINT8),
                             OIIO::TypeDesc::UINT8, img.data());
}

}  // namespace

void write_false_colour_png(const std::string& path, const WallMap& w, double decades,
                            int isolines) {
    double peak = 0;
    for (double v : w.values) peak = std::max(peak, v);
    std::vector<double> lit;
    for (double v : w.values)
        if (v > peak * std::pow(10.0, -decades)) lit.push_back(v);
    double low = peak;
    if (!lit.empty()) {
        std::nth_element(lit.begin(), lit.begin() + std::ptrdiff_t(lit.size() / 20), lit.end());
        low = lit[lit.size() / 20];
    }
    // Log range: from the 5th percentile of the lit pixels (at most `decades` below the peak)
    // to the peak, so the 15 isolines spread over what the wall shows (the report's Fig. 10).
    const double floor_v = peak > 0 ? std::max(low, peak * std::pow(10.0, -decades)) : 1.0;
    decades = peak > floor_v ? std::log10(peak / floor_v) : 1.0;
    std::vector<double> level(w.values.size());
    for (std::size_t i = 0; i < w.values.size(); ++i) {
        const double v = std::max(w.values[i], floor_v);
        level[i] = peak > 0 ? (std::log10(v) - std::log10(floor_v)) / decades : 0.0;  // 0…1
    }
    std::vector<unsigned char> img(w.values.size() * 3);
    for (std::size_t i = 0; i < level.size(); ++i) palette(level[i], &img[i * 3]);
    // Isolines: where the quantised log level changes between neighbours.
    auto band = [&](std::size_t i) { return int(std::floor(level[i] * isolines)); };
    if (isolines > 0)
        for (int y = 0; y < w.ny; ++y)
            for (int x = 0; x < w.nx; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(w.nx) + std::size_t(x);
                if (level[i] <= 0.0) continue;
                const bool edge = (x + 1 < w.nx && band(i) != band(i + 1)) ||
                                  (y + 1 < w.ny && band(i) != band(i + std::size_t(w.nx)));
                if (edge)
                    for (int c = 0; c < 3; ++c)
                        img[i * 3 + std::size_t(c)] = level[i] > 0.6 ? 30 : 235;
            }
    // Not measured is not dark: pixels the file covers less than half of get a grey-blue
    // diagonal hatch over the colour.
    if (w.covered.size() == w.values.size())
        for (int y = 0; y < w.ny; ++y)
            for (int x = 0; x < w.nx; ++x) {
                const std::size_t i = std::size_t(y) * std::size_t(w.nx) + std::size_t(x);
                if (w.covered[i] < 0.5f && (x + y) % 6 < 2)
                    img[i * 3] = 70, img[i * 3 + 1] = 80, img[i * 3 + 2] = 110;
            }
    write_png(path, w.nx, w.ny, img);
}

namespace {

// The EXR of a wall map at `exr`, written to a temporary name and renamed into place.
std::string write_wall_exr(const std::string& exr, const WallMap& w, const std::string& title) {
    check_header_text("title", title);  // the EXR's ImageDescription
    const bool cov = w.covered.size() == w.values.size() && !w.covered.empty();
    const int nc = cov ? 2 : 1;
    std::vector<float> px(w.values.size() * std::size_t(nc));
    for (std::size_t i = 0; i < w.values.size(); ++i) {
        px[i * std::size_t(nc)] = float(w.values[i]);
        if (cov) px[i * 2 + 1] = w.covered[i];
    }
    OIIO::ImageSpec spec(w.nx, w.ny, nc, OIIO::TypeDesc::FLOAT);
    spec.channelnames =
        cov ? std::vector<std::string>{"Y", "covered"} : std::vector<std::string>{"Y"};
    spec.attribute("compression", "zip");
    spec.attribute("nearfield.wall.distance_m", float(w.distance_m));
    const float ext[4] = {float(w.extent_m[0]), float(w.extent_m[1]), float(w.extent_m[2]),
                          float(w.extent_m[3])};
    spec.attribute("nearfield.wall.extent_m", OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, 4), ext);
    spec.attribute("nearfield.wall.units", w.units == "photometric" ? "lx" : "W/m^2");
    if (!title.empty()) spec.attribute("ImageDescription", title);
    detail::write_image_file(exr, spec, OIIO::TypeDesc::FLOAT, px.data());
    return exr;
}

}  // namespace

std::array<std::string, 2> wall_map_files(const std::string& dir, double distance_m,
                                          const std::string& suffix) {
    const std::string base = dir + "/" + wall_basename(distance_m) + suffix;
    return {base + ".exr", base + ".png"};
}

std::string write_wall_map(const std::string& dir, const WallMap& w, const std::string& title) {
    check_wall(w);
    const auto files = wall_map_files(dir, w.distance_m);
    const std::string exr = write_wall_exr(files[0], w, title);
    write_false_colour_png(files[1], w);
    return exr;
}

std::string write_difference_map(const std::string& dir, const WallMap& a, const WallMap& b,
                                 const std::string& title) {
    check_wall(a, "a"), check_wall(b, "b");
    if (a.nx != b.nx || a.ny != b.ny || a.extent_m != b.extent_m)
        throw InvalidArgument("difference map", "two walls on the same pixel grid",
                              std::to_string(a.nx) + "x" + std::to_string(a.ny) + " vs " +
                                  std::to_string(b.nx) + "x" + std::to_string(b.ny));
    WallMap d = a;
    std::vector<double> mag;
    mag.reserve(d.values.size());
    for (std::size_t i = 0; i < d.values.size(); ++i) {
        d.values[i] = a.values[i] - b.values[i];
        if (d.values[i] != 0.0) mag.push_back(std::fabs(d.values[i]));
    }
    // The colour scale saturates at the 98th percentile of |a − b| (where they differ), so
    // one hot spot does not wash out the rest of the pattern.
    double big = 0;
    if (!mag.empty()) {
        const std::size_t k = std::min(mag.size() - 1, std::size_t(0.98 * double(mag.size())));
        std::nth_element(mag.begin(), mag.begin() + std::ptrdiff_t(k), mag.end());
        big = mag[k];
    }
    const auto files = wall_map_files(dir, a.distance_m, "_difference");
    const std::string exr = write_wall_exr(files[0], d, title);
    // Diverging colours: blue where a < b, white where equal, red where a > b (the values
    // are in the EXR, the PNG is for looking).
    std::vector<unsigned char> img(d.values.size() * 3);
    for (std::size_t i = 0; i < d.values.size(); ++i) {
        const double t = big > 0 ? std::clamp(d.values[i] / big, -1.0, 1.0) : 0.0;
        const double r = t > 0 ? 1.0 : 1.0 + t, g = 1.0 - std::fabs(t), bl = t < 0 ? 1.0 : 1.0 - t;
        img[i * 3 + 0] = (unsigned char)std::lround(255 * (0.15 + 0.85 * r));
        img[i * 3 + 1] = (unsigned char)std::lround(255 * (0.15 + 0.85 * g));
        img[i * 3 + 2] = (unsigned char)std::lround(255 * (0.15 + 0.85 * bl));
    }
    write_png(files[1], d.nx, d.ny, img);
    return exr;
}

WallMap read_wall_map(const std::string& path) {
    // A regular file whose data window fits (open_image_for_reading), sized for the float
    // pixels read, the values kept as doubles and the covered channel.
    const auto in = detail::open_image_for_reading(path, "wall map",
                                                   sizeof(float) + sizeof(double) + sizeof(float));
    const OIIO::ImageSpec& spec = in->spec();
    WallMap w;
    w.nx = spec.width;
    w.ny = spec.height;
    w.distance_m = spec.get_float_attribute("nearfield.wall.distance_m", -1.0f);
    const OIIO::ParamValue* ext = spec.find_attribute("nearfield.wall.extent_m");
    if (w.distance_m <= 0 || !ext ||
        ext->nvalues() * int(ext->type().aggregate) * std::max(1, ext->type().arraylen) < 4)
        throw Error("not a wall map (missing nearfield.wall.* attributes)", path);
    const float* e = static_cast<const float*>(ext->data());
    w.extent_m = {e[0], e[1], e[2], e[3]};
    if (spec.get_string_attribute("nearfield.wall.units") == "lx") w.units = "photometric";
    // Channels by name: the file may hold `covered` beside Y, in either order.
    const int cy = std::max(0, spec.channelindex("Y")), cc = spec.channelindex("covered");
    std::vector<float> px(std::size_t(w.nx) * std::size_t(w.ny));
    if (!in->read_image(0, 0, cy, cy + 1, OIIO::TypeDesc::FLOAT, px.data()))
        throw Error("cannot read wall map: " + in->geterror(), path);
    w.values.assign(px.begin(), px.end());
    if (cc >= 0) {
        if (!in->read_image(0, 0, cc, cc + 1, OIIO::TypeDesc::FLOAT, px.data()))
            throw Error("cannot read wall map's covered channel: " + in->geterror(), path);
        w.covered = px;
    }
    // A map no function could read (NaN or infinite pixels, a reversed extent) is refused
    // here, naming the file, rather than by the first function given it.
    try {
        check_wall(w);
    } catch (const InvalidArgument& e) {
        throw Error("not a wall map the library can read", path, e.field(), e.expected(),
                    e.found());
    }
    return w;
}

}  // namespace nearfield

namespace nearfield {

namespace {

constexpr const char* kFarFieldFolder = "/far-field";

}  // namespace

void plan_wall_map(OutputPlan& plan, const std::string& dir, double distance_m,
                   const std::string& suffix, const std::string& what) {
    const auto paths = wall_map_files(dir, distance_m, suffix);
    const std::string name = what + " at " + message_number(distance_m) + " m";
    plan.output(paths[0], name).output(paths[1], name + " (PNG)");
}

void plan_rendered_wall(OutputPlan& plan, const std::string& dir, double distance_m,
                        bool with_far_field) {
    plan_wall_map(plan, dir, distance_m, {}, "the wall");
    if (!with_far_field) return;
    plan_wall_map(plan, dir + kFarFieldFolder, distance_m, {}, "the far-field wall");
    plan_wall_map(plan, dir, distance_m, "_difference", "the difference map");
}

RenderedWallFiles write_rendered_wall(const std::string& dir, const WallMap& w,
                                      const std::string& title, const WallMap* far) {
    RenderedWallFiles out;
    out.wall = write_wall_map(dir, w, title);
    if (far) {
        const OutputFolder folder(dir + kFarFieldFolder);
        out.far_field = write_wall_map(dir + kFarFieldFolder, *far, "far field, quadrature");
        out.difference = write_difference_map(dir, w, *far, "near field - far field");
    }
    return out;
}

}  // namespace nearfield

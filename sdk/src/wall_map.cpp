#include "nearfield/wall_map.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

#include "atomic_file.h"
#include "nearfield/error.h"

namespace nearfield {

std::vector<double> WallMap::xs() const {
    std::vector<double> v(static_cast<std::size_t>(nx));
    const double dx = (extent_m[2] - extent_m[0]) / nx;
    for (int i = 0; i < nx; ++i) v[std::size_t(i)] = extent_m[0] + (i + 0.5) * dx;
    return v;
}

std::vector<double> WallMap::ys() const {
    std::vector<double> v(static_cast<std::size_t>(ny));
    const double dy = (extent_m[3] - extent_m[1]) / ny;
    for (int i = 0; i < ny; ++i) v[std::size_t(i)] = extent_m[3] - (i + 0.5) * dy;
    return v;
}

WallMap make_wall(double distance_m, double half_angle_deg, int pixels) {
    if (!(distance_m > 0) || !std::isfinite(distance_m))
        throw InvalidArgument("wall distance", "a finite distance > 0 m",
                              std::to_string(distance_m));
    if (pixels < 2 || pixels > 8192)
        throw InvalidArgument("wall pixels", "2…8192", std::to_string(pixels));
    WallMap w;
    w.distance_m = distance_m;
    const double half = distance_m * std::tan(half_angle_deg * M_PI / 180.0);
    w.extent_m = {-half, -half, half, half};
    w.nx = w.ny = pixels;
    w.values.assign(std::size_t(pixels) * std::size_t(pixels), 0.0);
    return w;
}

WallMap make_wall(double distance_m, const WallWindow& win) {
    if (!(distance_m > 0) || !std::isfinite(distance_m))
        throw InvalidArgument("wall distance", "a finite distance > 0 m",
                              std::to_string(distance_m));
    const double a[4] = {win.x_min_deg, win.y_min_deg, win.x_max_deg, win.y_max_deg};
    for (double v : a)
        if (!(std::fabs(v) <= 80))
            throw InvalidArgument("wall window", "angles within ±80 deg", message_number(v));
    if (!(win.x_max_deg > win.x_min_deg) || !(win.y_max_deg > win.y_min_deg))
        throw InvalidArgument("wall window", "x_min < x_max and y_min < y_max",
                              message_number(win.x_min_deg) + "," + message_number(win.y_min_deg) +
                                  "," + message_number(win.x_max_deg) + "," +
                                  message_number(win.y_max_deg));
    if (!(win.pixel_deg > 0) || !(win.pixel_deg <= 10))
        throw InvalidArgument("wall pixel", "an angle in (0, 10] deg",
                              message_number(win.pixel_deg));
    const double rad = M_PI / 180.0, pitch = distance_m * std::tan(win.pixel_deg * rad);
    double e[4];
    for (int i = 0; i < 4; ++i) e[i] = distance_m * std::tan(a[i] * rad);
    // Whole pixels, the window grown symmetrically to fit them.
    const double wx = e[2] - e[0], wy = e[3] - e[1];
    const double nx = std::ceil(wx / pitch - 1e-9), ny = std::ceil(wy / pitch - 1e-9);
    if (nx > 8192 || ny > 8192)
        throw InvalidArgument("wall window", "at most 8192 pixels on a side",
                              message_number(nx) + " x " + message_number(ny) + " pixels of " +
                                  message_number(win.pixel_deg) + " deg");
    WallMap w;
    w.distance_m = distance_m;
    w.nx = std::max(2, int(nx));
    w.ny = std::max(2, int(ny));
    const double gx = 0.5 * (w.nx * pitch - wx), gy = 0.5 * (w.ny * pitch - wy);
    w.extent_m = {e[0] - gx, e[1] - gy, e[2] + gx, e[3] + gy};
    w.values.assign(std::size_t(w.nx) * std::size_t(w.ny), 0.0);
    return w;
}

std::string wall_basename(double distance_m) {
    return "wall_" + std::to_string(int(std::lround(distance_m * 100.0))) + "cm";
}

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

// The EXR of a wall map at `base`.exr, written to a temporary name and renamed into place.
std::string write_wall_exr(const std::string& base, const WallMap& w, const std::string& title) {
    const std::string exr = base + ".exr";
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

std::string write_wall_map(const std::string& dir, const WallMap& w, const std::string& title) {
    const std::string base = dir + "/" + wall_basename(w.distance_m);
    const std::string exr = write_wall_exr(base, w, title);
    write_false_colour_png(base + ".png", w);
    return exr;
}

std::string write_difference_map(const std::string& dir, const WallMap& a, const WallMap& b,
                                 const std::string& title) {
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
    const std::string base = dir + "/" + wall_basename(a.distance_m) + "_difference";
    const std::string exr = write_wall_exr(base, d, title);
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
    write_png(base + ".png", d.nx, d.ny, img);
    return exr;
}

WallMap read_wall_map(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error("cannot open wall map: " + OIIO::geterror(), path);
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
    return w;
}

WallError compare_walls(const WallMap& a, const WallMap& b, double half_angle_deg,
                        double lit_threshold) {
    if (a.nx != b.nx || a.ny != b.ny)
        throw InvalidArgument("wall maps", "the same pixel grid", "different sizes");
    if (!(lit_threshold > 0 && lit_threshold < 1))
        throw InvalidArgument("lit threshold", "a share of the peak in (0, 1)",
                              std::to_string(lit_threshold));
    const auto xs = b.xs(), ys = b.ys();
    const double t = std::tan(half_angle_deg * M_PI / 180.0);
    WallError r;
    for (int y = 0; y < b.ny; ++y)
        for (int x = 0; x < b.nx; ++x) {
            const double rho = std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]);
            if (rho <= t * b.distance_m) r.peak = std::max(r.peak, b.at(x, y));
        }
    double sum2 = 0;
    for (int y = 0; y < b.ny; ++y)
        for (int x = 0; x < b.nx; ++x) {
            const double rho = std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]);
            if (rho > t * b.distance_m) continue;
            const double d = (a.at(x, y) - b.at(x, y)) / r.peak;
            sum2 += d * d;
            r.max_rel_peak = std::max(r.max_rel_peak, std::fabs(d));
            ++r.pixels;
        }
    r.rms_rel_peak = r.pixels ? std::sqrt(sum2 / r.pixels) : 0.0;
    // The lit region, over the whole wall: the reference above its threshold.
    double peak_b = 0, peak_a = 0, lit2 = 0;
    for (double v : b.values) peak_b = std::max(peak_b, v);
    r.lit_threshold = lit_threshold;
    if (peak_b > 0) {
        for (std::size_t i = 0; i < b.values.size(); ++i) {
            if (!(b.values[i] > lit_threshold * peak_b)) continue;
            const double d = (a.values[i] - b.values[i]) / peak_b;
            lit2 += d * d;
            r.max_lit = std::max(r.max_lit, std::fabs(d));
            peak_a = std::max(peak_a, a.values[i]);
            ++r.lit_pixels;
        }
        r.rms_lit = r.lit_pixels ? std::sqrt(lit2 / r.lit_pixels) : 0.0;
        r.peak_ratio = peak_a / peak_b;
    }
    return r;
}

namespace {

// The column whose centre is nearest the horizontal angle x_deg.
int nearest_column(const WallMap& w, double x_deg) {
    const auto xs = w.xs();
    const double X = w.distance_m * std::tan(x_deg * M_PI / 180.0);
    int ix = 0;
    for (int i = 1; i < w.nx; ++i)
        if (std::fabs(xs[std::size_t(i)] - X) < std::fabs(xs[std::size_t(ix)] - X)) ix = i;
    return ix;
}

double degrees_seen(double coordinate, double distance) {
    return std::atan2(coordinate, distance) * 180.0 / M_PI;
}

}  // namespace

WallMap bin_wall(const WallMap& w, int n) {
    if (n < 1 || n > w.nx || n > w.ny)
        throw InvalidArgument("bin", "1 to the wall's pixels on a side", std::to_string(n));
    if (n == 1) return w;
    WallMap b;
    b.distance_m = w.distance_m;
    b.units = w.units;
    b.nx = w.nx / n, b.ny = w.ny / n;
    const double dx = (w.extent_m[2] - w.extent_m[0]) / w.nx,
                 dy = (w.extent_m[3] - w.extent_m[1]) / w.ny;
    // Rows run top to bottom: the blocks start at the top-left corner (xmin, ymax).
    b.extent_m = {w.extent_m[0], w.extent_m[3] - b.ny * n * dy, w.extent_m[0] + b.nx * n * dx,
                  w.extent_m[3]};
    // The mean of each n × n block of a per-pixel array (values, and covered when present).
    auto blocks = [&](auto&& at, auto& out) {
        out.assign(std::size_t(b.nx) * std::size_t(b.ny), 0);
        for (int by = 0; by < b.ny; ++by)
            for (int bx = 0; bx < b.nx; ++bx) {
                double sum = 0;
                for (int y = by * n; y < (by + 1) * n; ++y)
                    for (int x = bx * n; x < (bx + 1) * n; ++x)
                        sum += at(std::size_t(y) * std::size_t(w.nx) + std::size_t(x));
                out[std::size_t(by) * std::size_t(b.nx) + std::size_t(bx)] =
                    typename std::decay_t<decltype(out)>::value_type(sum / (double(n) * n));
            }
    };
    blocks([&](std::size_t i) { return w.values[i]; }, b.values);
    if (w.covered.size() == w.values.size())
        blocks([&](std::size_t i) { return double(w.covered[i]); }, b.covered);
    return b;
}

WallProfile vertical_profile(const WallMap& w, double x_deg) {
    if (!std::isfinite(x_deg))
        throw InvalidArgument("profile line", "a finite horizontal angle", message_number(x_deg));
    if (w.nx < 1 || w.ny < 1 || w.values.size() != std::size_t(w.nx) * std::size_t(w.ny))
        throw InvalidArgument("wall map", "nx x ny values", std::to_string(w.values.size()));
    const int ix = nearest_column(w, x_deg);
    const auto ys = w.ys();
    WallProfile p;
    p.x_deg = degrees_seen(w.xs()[std::size_t(ix)], w.distance_m);
    for (int iy = w.ny - 1; iy >= 0; --iy) {
        p.beta_deg.push_back(degrees_seen(ys[std::size_t(iy)], w.distance_m));
        p.values.push_back(w.at(ix, iy));
    }
    return p;
}

double hot_spot_x_deg(const WallMap& w) {
    if (w.values.empty()) throw InvalidArgument("wall map", "at least one pixel", "none");
    const std::size_t k =
        std::size_t(std::max_element(w.values.begin(), w.values.end()) - w.values.begin());
    return degrees_seen(w.xs()[k % std::size_t(w.nx)], w.distance_m);
}

WallError compare_walls_covered(const WallMap& a, const WallMap& b, double half_angle_deg,
                                double lit_threshold, int* uncovered_lit) {
    if (a.covered.size() != a.values.size() || a.covered.empty())
        throw InvalidArgument("wall coverage", "a test wall with a covered channel", "none");
    if (a.nx != b.nx || a.ny != b.ny)
        throw InvalidArgument("wall maps", "the same pixel grid", "different sizes");
    double peak = 0;
    for (double v : b.values) peak = std::max(peak, v);
    WallMap ta = a, tb = b;
    int left = 0;
    for (std::size_t i = 0; i < a.values.size(); ++i)
        if (a.covered[i] < 1.0f) {
            if (b.values[i] > lit_threshold * peak) ++left;
            ta.values[i] = tb.values[i] = 0.0;  // out of the lit region and of both peaks
        }
    if (uncovered_lit) *uncovered_lit = left;
    return compare_walls(ta, tb, half_angle_deg, lit_threshold);
}

CutOff find_cut_off(const WallMap& w, double x_deg, double floor) {
    if (!std::isfinite(x_deg))
        throw InvalidArgument("cut-off line", "a finite horizontal angle", message_number(x_deg));
    if (!(floor > 0 && floor < 1))
        throw InvalidArgument("cut-off floor", "a share of the peak in (0, 1)",
                              message_number(floor));
    CutOff c;
    c.x_deg = x_deg;
    if (w.nx == 0 || w.ny < 3 || !(w.distance_m > 0)) return c;
    const auto ys = w.ys();
    const int ix = nearest_column(w, x_deg);
    double peak = 0;
    for (double v : w.values) peak = std::max(peak, v);
    if (!(peak > 0)) return c;
    const double lo = floor * peak;
    // The column's brightest pixel, then upwards (rows run top to bottom: decreasing iy).
    int top = 0;
    for (int iy = 0; iy < w.ny; ++iy)
        if (w.at(ix, iy) > w.at(ix, top)) top = iy;
    if (!(w.at(ix, top) > lo)) return c;
    auto beta = [&](int iy) { return degrees_seen(ys[std::size_t(iy)], w.distance_m); };
    // Gradients between rows iy and iy − 1 (β increasing), while both are above the floor:
    // the step that crosses it is left out, since its far end has no meaningful log (a
    // signed light field rings through zero just above a blurred cut-off, and that step
    // would read as the steepest).
    std::vector<double> g, at;
    for (int iy = top; iy > 0; --iy) {
        const double e0 = w.at(ix, iy), e1 = w.at(ix, iy - 1);
        if (!(e0 > lo) || !(e1 > lo)) break;
        const double db = beta(iy - 1) - beta(iy);
        g.push_back(-(std::log10(e1) - std::log10(e0)) / db * 0.1);
        at.push_back(0.5 * (beta(iy - 1) + beta(iy)));
    }
    if (g.empty()) return c;
    const std::size_t k = std::size_t(std::max_element(g.begin(), g.end()) - g.begin());
    c.found = g[k] > 0;
    c.sharpness = g[k];
    c.position_deg = at[k];
    if (k > 0 && k + 1 < g.size()) {
        const double den = g[k - 1] - 2 * g[k] + g[k + 1];
        if (den < 0) c.position_deg += 0.5 * (g[k - 1] - g[k + 1]) / den * (at[k + 1] - at[k]);
    }
    return c;
}

CutOffComparison compare_cut_offs(const WallMap& a, const WallMap& b,
                                  const std::vector<double>& x_deg, double floor) {
    if (a.nx != b.nx || a.ny != b.ny)
        throw InvalidArgument("wall maps", "the same pixel grid", "different sizes");
    CutOffComparison r;
    for (double x : x_deg) {
        r.test.push_back(find_cut_off(a, x, floor));
        r.reference.push_back(find_cut_off(b, x, floor));
        const CutOff &t = r.test.back(), &ref = r.reference.back();
        if (!ref.found || !t.found) continue;
        const double ratio = t.sharpness / ref.sharpness;
        r.max_position_error_deg =
            std::max(r.max_position_error_deg, std::fabs(t.position_deg - ref.position_deg));
        r.min_sharpness_ratio = r.lines ? std::min(r.min_sharpness_ratio, ratio) : ratio;
        r.max_sharpness_ratio = r.lines ? std::max(r.max_sharpness_ratio, ratio) : ratio;
        ++r.lines;
    }
    return r;
}

}  // namespace nearfield

#include "nearfield/wall_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <type_traits>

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

void check_wall(const WallMap& w, const std::string& what) {
    if (!(w.distance_m > 0) || !std::isfinite(w.distance_m))
        throw InvalidArgument(what + ".distance_m", "a finite distance > 0 m",
                              message_number(w.distance_m));
    const auto& e = w.extent_m;
    if (!std::all_of(e.begin(), e.end(), [](double v) { return std::isfinite(v); }) ||
        !(e[0] < e[2]) || !(e[1] < e[3]))
        throw InvalidArgument(what + ".extent_m", "finite xmin < xmax, ymin < ymax (m)",
                              message_number(e[0]) + ", " + message_number(e[1]) + ", " +
                                  message_number(e[2]) + ", " + message_number(e[3]));
    const std::size_t n = std::size_t(std::max(w.nx, 0)) * std::size_t(std::max(w.ny, 0));
    if (w.nx < 1 || w.ny < 1 || w.values.size() != n)
        throw InvalidArgument(what + ".values", "nx x ny values, nx and ny >= 1",
                              std::to_string(w.nx) + " x " + std::to_string(w.ny) + ", " +
                                  std::to_string(w.values.size()) + " values");
    for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(w.values[i]))
            throw InvalidArgument(what + ".values", "finite values",
                                  message_number(w.values[i]) + " at row " +
                                      std::to_string(i / std::size_t(w.nx)) + ", column " +
                                      std::to_string(i % std::size_t(w.nx)));
    if (!w.covered.empty() && w.covered.size() != n)
        throw InvalidArgument(what + ".covered", "none or nx x ny shares",
                              std::to_string(w.covered.size()));
    if (w.units != "radiometric" && w.units != "photometric")
        throw InvalidArgument(what + ".units", "'radiometric' or 'photometric'",
                              "'" + w.units + "'");
}

WallMap make_wall(double distance_m, double half_angle_deg, int pixels) {
    if (!(distance_m > 0) || !std::isfinite(distance_m))
        throw InvalidArgument("wall distance", "a finite distance > 0 m",
                              std::to_string(distance_m));
    if (pixels < 2 || pixels > 8192)
        throw InvalidArgument("wall pixels", "2…8192", std::to_string(pixels));
    // The window's rule (make_wall with a WallWindow below): ±80° at most; NaN or ±90°
    // made a wall of NaN or infinite extent.
    if (!(half_angle_deg > 0) || !(half_angle_deg <= 80))
        throw InvalidArgument("wall half angle", "an angle in (0, 80] deg",
                              message_number(half_angle_deg));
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

WallError compare_walls(const WallMap& a, const WallMap& b, double half_angle_deg,
                        double lit_threshold) {
    check_wall(a, "a"), check_wall(b, "b");
    if (a.nx != b.nx || a.ny != b.ny)
        throw InvalidArgument("wall maps", "the same pixel grid", "different sizes");
    if (!(lit_threshold > 0 && lit_threshold < 1))
        throw InvalidArgument("lit threshold", "a share of the peak in (0, 1)",
                              std::to_string(lit_threshold));
    if (!(half_angle_deg > 0) || !(half_angle_deg < 90))
        throw InvalidArgument("half angle", "an angle in (0, 90) deg",
                              message_number(half_angle_deg));
    const auto xs = b.xs(), ys = b.ys();
    const double t = std::tan(half_angle_deg * M_PI / 180.0);
    WallError r;
    for (int y = 0; y < b.ny; ++y)
        for (int x = 0; x < b.nx; ++x) {
            const double rho = std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]);
            if (rho <= t * b.distance_m) r.peak = std::max(r.peak, b.at(x, y));
        }
    // A reference dark over the region has no peak to be relative to: the test's own
    // peak there is the scale (a lit test against a dark reference is 100% off), and two
    // dark walls agree (0, where 0/0 printed "RMS nan%").
    double scale = r.peak;
    if (!(scale > 0))
        for (int y = 0; y < b.ny; ++y)
            for (int x = 0; x < b.nx; ++x)
                if (std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]) <= t * b.distance_m)
                    scale = std::max(scale, std::fabs(a.at(x, y)));
    double sum2 = 0;
    for (int y = 0; y < b.ny; ++y)
        for (int x = 0; x < b.nx; ++x) {
            const double rho = std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]);
            if (rho > t * b.distance_m) continue;
            const double diff = a.at(x, y) - b.at(x, y);
            const double d = diff == 0 ? 0.0 : diff / scale;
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
    check_wall(w);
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
    check_wall(w);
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
    check_wall(w);
    const std::size_t k =
        std::size_t(std::max_element(w.values.begin(), w.values.end()) - w.values.begin());
    return degrees_seen(w.xs()[k % std::size_t(w.nx)], w.distance_m);
}

WallError compare_walls_covered(const WallMap& a, const WallMap& b, double half_angle_deg,
                                double lit_threshold, int* uncovered_lit) {
    check_wall(a, "a"), check_wall(b, "b");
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
    check_wall(w);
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
    check_wall(a, "a"), check_wall(b, "b");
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

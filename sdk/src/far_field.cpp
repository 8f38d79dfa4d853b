#include "nearfield/far_field.h"

#include <algorithm>
#include <cmath>

#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/quadrature.h"
#include "nearfield/text_file.h"
#include "nearfield/wall_map.h"

namespace nearfield {

double flux_in_cone(const LightField& lf, Vec3 axis, double half_angle_deg, int channel) {
    if (!(half_angle_deg > 0) || !(half_angle_deg < 90))
        throw InvalidArgument("half_angle_deg", "in (0, 90)", std::to_string(half_angle_deg));
    const Vec3 a = normalize(axis);
    // An orthonormal frame around the axis.
    const Vec3 helper = std::fabs(a.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    Vec3 e1 = normalize(helper - dot(helper, a) * a);
    const Vec3 e2{a.y * e1.z - a.z * e1.y, a.z * e1.x - a.x * e1.z, a.x * e1.y - a.y * e1.x};
    const double tmax = half_angle_deg * M_PI / 180.0;
    // 12-point Gauss–Legendre on [0, θmax], 48 φ samples.
    const GaussRule& g = gauss_legendre(12);
    double sum = 0;
    for (int i = 0; i < 12; ++i) {
        const double x = g.x[std::size_t(i)], w = g.w[std::size_t(i)];
        const double th = 0.5 * tmax * (1 + x);
        double ring = 0;
        for (int j = 0; j < 48; ++j) {
            const double ph = 2 * M_PI * (j + 0.5) / 48;
            const Vec3 d = std::cos(th) * a + (std::sin(th) * std::cos(ph)) * e1 + (std::sin(th) * std::sin(ph)) * e2;
            ring += lf.intensity(d, channel);
        }
        sum += w * 0.5 * tmax * std::sin(th) * ring * (2 * M_PI / 48);
    }
    return sum;
}

IntensityTable intensity_table(const LightField& lf, const std::vector<double>& c_deg, const std::vector<double>& gamma_deg,
                               int channel) {
    if (c_deg.empty() || gamma_deg.empty())
        throw InvalidArgument("intensity grid", "at least one C and one gamma angle", "an empty list");
    for (double a : c_deg)
        if (!std::isfinite(a)) throw InvalidArgument("C angle", "finite degrees", std::to_string(a));
    for (double a : gamma_deg)
        if (!std::isfinite(a)) throw InvalidArgument("gamma angle", "finite degrees", std::to_string(a));
    IntensityTable t{c_deg, gamma_deg, std::vector<double>(c_deg.size() * gamma_deg.size())};
    parallel_chunks(c_deg.size(), 0, [&](int, std::uint64_t ic) {
        const double c = c_deg[ic] * M_PI / 180;
        for (std::size_t ig = 0; ig < gamma_deg.size(); ++ig) {
            const double g = gamma_deg[ig] * M_PI / 180;
            t.values[ic * gamma_deg.size() + ig] =
                lf.intensity({std::sin(g) * std::cos(c), std::sin(g) * std::sin(c), std::cos(g)}, channel);
        }
    });
    return t;
}

void write_intensity_csv(const std::string& path, const IntensityTable& t, const std::string& unit) {
    write_text_file(path, [&](std::ostream& f) {
        f << "# far-field intensity in " << unit << "; gamma from the optical axis +z, C from +x towards +y\n";
        f << "gamma_deg\\C_deg";
        for (double c : t.c_deg) f << ',' << c;
        f << '\n';
        f.precision(9);
        for (std::size_t ig = 0; ig < t.gamma_deg.size(); ++ig) {
            f << t.gamma_deg[ig];
            for (std::size_t ic = 0; ic < t.c_deg.size(); ++ic) f << ',' << t.at(ic, ig);
            f << '\n';
        }
    });
}

NearFarDiscrepancy near_far_discrepancy(const LightField& lf, double d, double half_angle_deg, int pixels, int channel) {
    WallMap w = make_wall(d, half_angle_deg, pixels);
    const auto xs = w.xs(), ys = w.ys();
    WallMap nearw = w, farw = w;
    nearw.values = lf.wall_irradiance(d, xs, ys, channel);
    farw.values = lf.far_field_wall(d, xs, ys, channel);
    const WallError e = compare_walls(farw, nearw, half_angle_deg);
    return {d, e.rms_rel_peak, e.max_rel_peak};
}

double far_field_distance(const LightField& lf, double tol, double d_min, double d_max, double half_angle_deg, int channel) {
    if (!(d_min > lf.s_distance()) || !(d_max > d_min))
        throw InvalidArgument("distance range", "z_S < d_min < d_max", std::to_string(d_min) + "…" + std::to_string(d_max));
    // 61 x 61 wall pixels (exact formulas, cheap); 31 x 31 for cylindrical files, whose walls
    // are Gauss–Legendre sums over S (~10^4 radiance evaluations per pixel).
    const int pixels = lf.planar() ? 61 : 31;
    auto bad = [&](double d) { return near_far_discrepancy(lf, d, half_angle_deg, pixels, channel).rms_rel_peak > tol; };
    if (!bad(d_min)) return d_min;
    if (bad(d_max)) return d_max;
    double lo = d_min, hi = d_max;
    while (hi / lo > 1.01) {
        const double mid = std::sqrt(lo * hi);
        (bad(mid) ? lo : hi) = mid;
    }
    return hi;
}

ClampCost negative_intensity(const IntensityTable& t) {
    ClampCost r;
    const std::size_t nc = t.c_deg.size(), ng = t.gamma_deg.size();
    double negative = 0, positive = 0;
    for (std::size_t ig = 0; ig < ng; ++ig) {
        // The trapezoid rule's weight of node ig in γ, times sin γ (the solid angle).
        const double lo = ig > 0 ? t.gamma_deg[ig - 1] : t.gamma_deg[ig], hi = ig + 1 < ng ? t.gamma_deg[ig + 1] : t.gamma_deg[ig];
        const double w = 0.5 * (hi - lo) * M_PI / 180.0 * std::sin(t.gamma_deg[ig] * M_PI / 180.0);
        for (std::size_t ic = 0; ic < nc; ++ic) {
            const double v = t.at(ic, ig);
            if (v < 0) ++r.values, negative -= v * w;
            else positive += v * w;
        }
    }
    r.flux_fraction = positive > 0 ? negative / positive : 0.0;
    return r;
}

}  // namespace nearfield

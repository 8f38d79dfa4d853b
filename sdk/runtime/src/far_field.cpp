#include "nearfield/far_field.h"

#include <algorithm>
#include <cmath>

#include "nearfield/error.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"
#include "nearfield/quadrature.h"
#include "nearfield/size_limit.h"
#include "nearfield/text_file.h"
#include "nearfield/wall_map.h"

namespace nearfield {

namespace {

// Bytes a table holds per (C, γ) direction: its value and its covered flag.
constexpr std::uint64_t kTableBytesPerDirection = sizeof(double) + 1;

// How many angles 0, step, 2·step, … ≤ last there are (as a double: a step of 1e-300 counts
// more than 64 bits hold). step > 0, last >= 0.
double angle_count(double step, double last) { return std::floor(last / step + 1e-9) + 1; }

// The grid of nc x ng directions (each count + 1 for a closing angle) checked against the
// array limit before any list of angles exists; `field` names the request's steps.
void check_grid_size(const std::string& field, double nc, double ng) {
    const double n = (nc + 1) * (ng + 1);
    check_array_size(field, n < 1.8e19 ? std::uint64_t(n) : UINT64_MAX, kTableBytesPerDirection,
                     "directions");
}

// 0, step, 2·step, … up to `last`: with `last` itself appended when `include_last` and the
// step does not reach it exactly, without it when not. Sized by check_grid_size first.
std::vector<double> uniform_angles(double step, double last, bool include_last) {
    std::vector<double> v;
    const long n = std::lround(angle_count(step, last)) - 1;
    v.reserve(std::size_t(n) + 2);
    for (long i = 0; i <= n; ++i) v.push_back(std::min(last, double(i) * step));
    if (include_last && std::fabs(v.back() - last) > 1e-9) v.push_back(last);
    if (!include_last && std::fabs(v.back() - last) <= 1e-9) v.pop_back();
    return v;
}

}  // namespace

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
            const Vec3 d = std::cos(th) * a + (std::sin(th) * std::cos(ph)) * e1 +
                           (std::sin(th) * std::sin(ph)) * e2;
            ring += lf.intensity(d, channel);
        }
        sum += w * 0.5 * tmax * std::sin(th) * ring * (2 * M_PI / 48);
    }
    return sum;
}

IntensityTable intensity_table(const LightField& lf, const std::vector<double>& c_deg,
                               const std::vector<double>& gamma_deg, int channel) {
    if (c_deg.empty() || gamma_deg.empty())
        throw InvalidArgument("intensity grid", "at least one C and one gamma angle",
                              "an empty list");
    for (double a : c_deg)
        if (!std::isfinite(a))
            throw InvalidArgument("C angle", "finite degrees", std::to_string(a));
    for (double a : gamma_deg)
        if (!std::isfinite(a))
            throw InvalidArgument("gamma angle", "finite degrees", std::to_string(a));
    check_grid_size("intensity grid", double(c_deg.size()) - 1, double(gamma_deg.size()) - 1);
    IntensityTable t{c_deg, gamma_deg, std::vector<double>(c_deg.size() * gamma_deg.size()),
                     std::vector<unsigned char>(c_deg.size() * gamma_deg.size(), 0)};
    // One report per C plane: a fine grid (0.1° x 0.1°: 6.5 million directions) takes minutes,
    // and the progress is also where a cancelled call stops (cancel.h).
    Progress progress("intensity", c_deg.size(), "C planes");
    parallel_chunks(c_deg.size(), 0, [&](int, std::uint64_t ic) {
        const double c = c_deg[ic] * M_PI / 180;
        for (std::size_t ig = 0; ig < gamma_deg.size(); ++ig) {
            const double g = gamma_deg[ig] * M_PI / 180;
            const Vec3 dir{std::sin(g) * std::cos(c), std::sin(g) * std::sin(c), std::cos(g)};
            t.values[ic * gamma_deg.size() + ig] = lf.intensity(dir, channel);
            t.covered[ic * gamma_deg.size() + ig] = lf.covers_direction(dir) ? 1 : 0;
        }
        progress.add(1);
    });
    progress.finish();
    return t;
}

IntensityTable intensity_grid(const LightField& lf, double c_step_deg, double gamma_step_deg,
                              double gamma_max_deg, int channel) {
    if (!(c_step_deg > 0) || !(c_step_deg <= 360))
        throw InvalidArgument("c_step_deg", "a step in (0, 360] degrees",
                              message_number(c_step_deg));
    if (!(gamma_step_deg > 0) || !(gamma_step_deg <= 180))
        throw InvalidArgument("gamma_step_deg", "a step in (0, 180] degrees",
                              message_number(gamma_step_deg));
    if (!(gamma_max_deg >= 0) || !(gamma_max_deg <= 180))
        throw InvalidArgument("gamma_max_deg", "0 to 180 degrees", message_number(gamma_max_deg));
    check_grid_size("c_step_deg x gamma_step_deg", angle_count(c_step_deg, 360.0),
                    angle_count(gamma_step_deg, gamma_max_deg));
    return intensity_table(lf, uniform_angles(c_step_deg, 360.0, false),
                           uniform_angles(gamma_step_deg, gamma_max_deg, true), channel);
}

double table_flux(const std::vector<double>& c_deg, const std::vector<double>& g_deg,
                  const std::vector<double>& values) {
    const std::size_t nc = c_deg.size(), ng = g_deg.size();
    if (nc == 0 || ng == 0 || values.size() != nc * ng)
        throw InvalidArgument("intensity table", "values for every (C, gamma) of the grid",
                              std::to_string(values.size()) + " values for " + std::to_string(nc) +
                                  " x " + std::to_string(ng));
    const double rad = M_PI / 180;
    // γ: on [a, b] the interpolant is I_a (1 − τ) + I_b τ, τ = (γ − a)/(b − a); its weights
    // against sin γ dγ are ∫(1 − τ) sin γ dγ and ∫τ sin γ dγ, in closed form:
    // ∫τ sin γ = (sin b − sin a)/(b − a) − cos b.
    std::vector<double> wg(ng, 0.0);
    for (std::size_t j = 0; j + 1 < ng; ++j) {
        const double a = g_deg[j] * rad, b = g_deg[j + 1] * rad, h = b - a;
        if (!(h > 0)) continue;
        const double whole = std::cos(a) - std::cos(b);
        const double upper = (std::sin(b) - std::sin(a)) / h - std::cos(b);
        wg[j] += whole - upper;
        wg[j + 1] += upper;
    }
    // C: linear between planes, each plane weighted by half its two neighbouring gaps; a
    // table whose last plane is below 360° wraps to the first (EULUMDAT), one listing 360°
    // closes the circle itself (IES). A single plane stands for the whole circle.
    std::vector<double> wc(nc, 0.0);
    if (nc == 1) wc[0] = 2 * M_PI;
    for (std::size_t i = 0; i + 1 < nc; ++i) {
        const double h = (c_deg[i + 1] - c_deg[i]) * rad;
        wc[i] += 0.5 * h, wc[i + 1] += 0.5 * h;
    }
    if (nc > 1 && c_deg.back() < 360 - 1e-9) {
        const double h = (c_deg.front() + 360 - c_deg.back()) * rad;
        wc[nc - 1] += 0.5 * h, wc[0] += 0.5 * h;
    }
    double sum = 0;
    for (std::size_t i = 0; i < nc; ++i)
        for (std::size_t j = 0; j < ng; ++j) sum += wc[i] * wg[j] * values[i * ng + j];
    return sum;
}

const std::vector<std::pair<double, double>>& far_field_step_ladder() {
    static const std::vector<std::pair<double, double>> ladder = {
        {15, 5}, {10, 2.5}, {5, 1}, {5, 0.5}, {2.5, 0.5}, {2.5, 0.25}, {1, 0.1}};
    return ladder;
}

double lumens_per_unit(const LightField& lf, std::optional<double> efficacy,
                       const std::string& holds) {
    if (lf.header().units == Units::Photometric) return 1.0;
    const double eff = efficacy.value_or(0);
    if (!(efficacy && eff > 0 && std::isfinite(eff)))
        throw InvalidArgument("efficacy",
                              "finite lm/W > 0 for a radiometric light field (" + holds + ")",
                              efficacy ? message_number(eff) : "none given");
    return eff;
}

FarFieldGrid far_field_grid(const LightField& lf, const FarFieldGridRequest& q) {
    auto bad_step = [](double s, double whole) { return !(s >= 0) || !(s <= whole); };
    if (bad_step(q.c_step_deg, 360) || bad_step(q.gamma_step_deg, 180) || !(q.gamma_max_deg > 0) ||
        !(q.gamma_max_deg <= 180))
        throw InvalidArgument(
            q.format + " grid",
            "0 <= C step <= 360, 0 <= gamma step <= 180 (0: chosen), 0 < gamma max <= 180",
            message_number(q.c_step_deg) + ", " + message_number(q.gamma_step_deg) + ", " +
                message_number(q.gamma_max_deg));
    // Below 1e-6 no rung can hold the flux (the table's float32 values and its quadrature
    // are not that close), so 1e-300 ran the whole ladder for minutes before refusing.
    if (!(q.flux_tolerance >= kMinFluxTolerance && q.flux_tolerance <= 1))
        throw InvalidArgument("flux tolerance", "a fraction in [1e-6, 1]",
                              message_number(q.flux_tolerance));
    const double flux = lf.flux(q.channel);
    if (!(flux > 0)) throw InvalidArgument("light field", "a positive flux", message_number(flux));
    auto make = [&](double cs, double gs) {
        FarFieldGrid g;
        g.c_step_deg = cs, g.gamma_step_deg = gs;
        check_grid_size(q.format + " grid", angle_count(cs, 360.0),
                        angle_count(gs, q.gamma_max_deg));
        const std::vector<double> c = uniform_angles(cs, 360.0, q.close_circle),
                                  gamma = uniform_angles(gs, q.gamma_max_deg, true);
        // (C, γ) of the file is the direction (sin γ cos C, −sin γ sin C, cos γ): azimuth −C.
        std::vector<double> c_ours(c.size());
        for (std::size_t i = 0; i < c.size(); ++i) c_ours[i] = -c[i];
        g.table = intensity_table(lf, c_ours, gamma, q.channel);
        g.table.c_deg = c;
        g.flux_ratio = table_flux(c, gamma, g.table.values) / flux;
        return g;
    };
    auto holds = [&](const FarFieldGrid& g) {
        return std::fabs(g.flux_ratio - 1) <= q.flux_tolerance;
    };
    // From the table's own covered flags (intensity_table computed them, in parallel, for
    // the same directions): a serial second pass over 6.5 million directions took most of
    // a 0.1° export's minutes, after the cancellable part.
    auto coverage = [&](FarFieldGrid& g) {
        const IntensityTable& t = g.table;
        const std::size_t ng = t.gamma_deg.size();
        for (std::size_t i = 0; i < t.covered.size(); ++i) {
            if (t.covered[i])
                g.covered_gamma_max_deg = std::max(g.covered_gamma_max_deg, t.gamma_deg[i % ng]);
            else
                ++g.uncovered;
        }
        return g;
    };
    auto percent = [](double r) { return message_number(std::round(1e4 * r) / 100) + "%"; };
    if (q.c_step_deg > 0 && q.gamma_step_deg > 0) {
        FarFieldGrid g = make(q.c_step_deg, q.gamma_step_deg);
        if (!holds(g))
            throw Error("the " + q.format + " grid is too coarse for this beam", {},
                        "grid " + message_number(q.c_step_deg) + " x " +
                            message_number(q.gamma_step_deg) + " deg (C x gamma)",
                        "a table within " + percent(q.flux_tolerance) +
                            " of the light field's flux (leave the steps out to have them chosen)",
                        percent(g.flux_ratio) + " of it");
        return coverage(g);
    }
    FarFieldGrid g;
    for (const auto& [cs, gs] : far_field_step_ladder()) {
        g = make(q.c_step_deg > 0 ? q.c_step_deg : cs,
                 q.gamma_step_deg > 0 ? q.gamma_step_deg : gs);
        g.chosen = true;
        if (holds(g)) return coverage(g);
    }
    throw Error("no " + q.format + " grid of the ladder holds this beam's flux", {}, "grid",
                "a table within " + percent(q.flux_tolerance) + " of the light field's flux",
                percent(g.flux_ratio) + " at " + message_number(g.c_step_deg) + " x " +
                    message_number(g.gamma_step_deg) + " deg");
}

void write_intensity_csv(const std::string& path, const IntensityTable& t,
                         const std::string& unit) {
    write_text_file(path, [&](std::ostream& f) {
        f << "# far-field intensity in " << unit
          << "; gamma from the optical axis +z, C from +x towards +y; nan: a direction the file "
             "does not measure\n";
        f << "gamma_deg\\C_deg";
        for (double c : t.c_deg) f << ',' << c;
        f << '\n';
        f.precision(9);
        for (std::size_t ig = 0; ig < t.gamma_deg.size(); ++ig) {
            f << t.gamma_deg[ig];
            for (std::size_t ic = 0; ic < t.c_deg.size(); ++ic) {
                const std::size_t i = ic * t.gamma_deg.size() + ig;
                if (i < t.covered.size() && !t.covered[i])
                    f << ",nan";
                else
                    f << ',' << t.values[i];
            }
            f << '\n';
        }
    });
}

NearFarDiscrepancy near_far_discrepancy(const LightField& lf, double d, double half_angle_deg,
                                        int pixels, int channel) {
    WallMap w = make_wall(d, half_angle_deg, pixels);
    const auto xs = w.xs(), ys = w.ys();
    WallMap nearw = w, farw = w;
    nearw.values = lf.wall_irradiance(d, xs, ys, channel);
    farw.values = lf.far_field_wall(d, xs, ys, channel);
    const WallError e = compare_walls(farw, nearw, half_angle_deg);
    return {d, e.rms_rel_peak, e.max_rel_peak};
}

double far_field_distance(const LightField& lf, double tol, double d_min, double d_max,
                          double half_angle_deg, int channel) {
    if (!(tol > 0) || !std::isfinite(tol))
        throw InvalidArgument("tolerance", "a finite RMS share > 0", message_number(tol));
    if (!(d_min > lf.s_distance()) || !(d_max > d_min))
        throw InvalidArgument("distance range", "z_S < d_min < d_max",
                              std::to_string(d_min) + "…" + std::to_string(d_max));
    // 61 x 61 wall pixels (exact formulas, cheap); 31 x 31 for cylindrical files, whose walls
    // are Gauss–Legendre sums over S (~10^4 radiance evaluations per pixel).
    const int pixels = lf.planar() ? 61 : 31;
    auto bad = [&](double d) {
        return near_far_discrepancy(lf, d, half_angle_deg, pixels, channel).rms_rel_peak > tol;
    };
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
        const double lo = ig > 0 ? t.gamma_deg[ig - 1] : t.gamma_deg[ig],
                     hi = ig + 1 < ng ? t.gamma_deg[ig + 1] : t.gamma_deg[ig];
        const double w = 0.5 * (hi - lo) * M_PI / 180.0 * std::sin(t.gamma_deg[ig] * M_PI / 180.0);
        for (std::size_t ic = 0; ic < nc; ++ic) {
            const double v = t.at(ic, ig);
            if (v < 0)
                ++r.values, negative -= v * w;
            else
                positive += v * w;
        }
    }
    r.flux_fraction = positive > 0 ? negative / positive : 0.0;
    return r;
}

}  // namespace nearfield

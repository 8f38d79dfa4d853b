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

namespace {

void check_table(const std::vector<double>& c_deg, const std::vector<double>& g_deg,
                 const std::vector<double>& values) {
    const std::size_t nc = c_deg.size(), ng = g_deg.size();
    if (nc == 0 || ng == 0 || values.size() != nc * ng)
        throw InvalidArgument("intensity table", "values for every (C, gamma) of the grid",
                              std::to_string(values.size()) + " values for " + std::to_string(nc) +
                                  " x " + std::to_string(ng));
}

// C: linear between planes, each plane weighted by half its two neighbouring gaps (radians);
// a table whose last plane is below 360° wraps to the first (EULUMDAT), one listing 360°
// closes the circle itself (IES). A single plane stands for the whole circle. On a uniform
// grid these are also eulumdat's rectangles ΔC·I(Cᵢ) (calculations.rs, downward_no_symmetry).
std::vector<double> c_weights(const std::vector<double>& c_deg) {
    const std::size_t nc = c_deg.size();
    const double rad = M_PI / 180;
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
    return wc;
}

// Each γ rule's weights of the nodes (TableFluxRules), per radian of C.
struct GammaWeights {
    std::vector<double> exact, trapezoid, zonal;
};
GammaWeights gamma_weights(const std::vector<double>& g_deg) {
    const std::size_t ng = g_deg.size();
    const double rad = M_PI / 180;
    GammaWeights w{std::vector<double>(ng, 0.0), std::vector<double>(ng, 0.0),
                   std::vector<double>(ng, 0.0)};
    for (std::size_t j = 0; j + 1 < ng; ++j) {
        const double a = g_deg[j] * rad, b = g_deg[j + 1] * rad, h = b - a;
        if (!(h > 0)) continue;
        // On [a, b] the interpolant is I_a (1 − τ) + I_b τ, τ = (γ − a)/(b − a); its weights
        // against sin γ dγ are ∫(1 − τ) sin γ dγ and ∫τ sin γ dγ, in closed form:
        // ∫τ sin γ = (sin b − sin a)/(b − a) − cos b.
        const double whole = std::cos(a) - std::cos(b);
        const double upper = (std::sin(b) - std::sin(a)) / h - std::cos(b);
        w.exact[j] += whole - upper, w.exact[j + 1] += upper;
        w.trapezoid[j] += 0.5 * h * std::sin(a), w.trapezoid[j + 1] += 0.5 * h * std::sin(b);
        w.zonal[j] += 0.5 * whole, w.zonal[j + 1] += 0.5 * whole;
    }
    return w;
}

}  // namespace

TableFluxRules table_flux_rules(const std::vector<double>& c_deg, const std::vector<double>& g_deg,
                                const std::vector<double>& values) {
    check_table(c_deg, g_deg, values);
    const std::size_t nc = c_deg.size(), ng = g_deg.size();
    const std::vector<double> wc = c_weights(c_deg);
    const GammaWeights wg = gamma_weights(g_deg);
    TableFluxRules r;
    for (std::size_t i = 0; i < nc; ++i)
        for (std::size_t j = 0; j < ng; ++j) {
            const double v = values[i * ng + j];
            r.exact += wc[i] * wg.exact[j] * v;
            r.trapezoid += wc[i] * wg.trapezoid[j] * v;
            r.zonal += wc[i] * wg.zonal[j] * v;
            r.plane_mean += 2 * M_PI / double(nc) * wg.trapezoid[j] * v;
        }
    return r;
}

double table_flux(const std::vector<double>& c_deg, const std::vector<double>& g_deg,
                  const std::vector<double>& values) {
    return table_flux_rules(c_deg, g_deg, values).exact;
}

const std::vector<std::pair<double, double>>& far_field_step_ladder() {
    // The rules of TableFluxRules agree in C (the same trapezoid weights) and differ in γ by
    // O(h²) of the beam's curvature, so γ is refined before C: 10 x 1 between 10 x 2.5 and
    // 5 x 1 (the demo's first non-negative headlight file: 10 x 2.5 held 99.72% exactly but
    // 98.68% by the trapezoid and 98.37% by eulumdat's IES import), 1 x 0.25 before 1 x 0.1.
    static const std::vector<std::pair<double, double>> ladder = {
        {15, 5},    {10, 2.5},   {10, 1},   {5, 1},  {5, 0.5},
        {2.5, 0.5}, {2.5, 0.25}, {1, 0.25}, {1, 0.1}};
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
        // The signed values: the grid decides how well the rules agree, not what a signed file
        // rings below 0. Written as 0, that ringing adds its share to every reader's flux
        // (ClampCost, reported by the exports): the small preset's signed headlight +5.3% on
        // any grid, the demo's headlight preset +0.2%.
        const TableFluxRules r = table_flux_rules(c, gamma, g.table.values);
        g.flux_ratios = {r.exact / flux, r.trapezoid / flux, r.zonal / flux, r.plane_mean / flux};
        g.flux_ratio = g.flux_ratios.exact;
        return g;
    };
    auto holds = [&](const FarFieldGrid& g) {
        const TableFluxRules& r = g.flux_ratios;
        // Not the planes' mean: its error is C = 0's share counted twice, (I(C = 0) / mean − 1)
        // / (planes + 1), which a beam dark at C = 0 keeps near −1 / (planes + 1) (the CLI's
        // sample at 2.5°: 99.31% while the other rules held 100.00%); only 1° planes would
        // hold it, 2.5 times the table, for one reader's import of IES files.
        for (double x : {r.exact, r.trapezoid, r.zonal})
            if (!(std::fabs(x - 1) <= q.flux_tolerance)) return false;
        return true;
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
    auto found = [&](const FarFieldGrid& g) {
        const TableFluxRules& r = g.flux_ratios;
        return percent(r.exact) + " of it exactly, " + percent(r.trapezoid) +
               " by the trapezoid in gamma, " + percent(r.zonal) + " by zones, " +
               percent(r.plane_mean) + " by the planes' mean";
    };
    if (q.c_step_deg > 0 && q.gamma_step_deg > 0) {
        FarFieldGrid g = make(q.c_step_deg, q.gamma_step_deg);
        if (!holds(g))
            throw Error(
                "the " + q.format + " grid is too coarse for this beam", {},
                "grid " + message_number(q.c_step_deg) + " x " + message_number(q.gamma_step_deg) +
                    " deg (C x gamma)",
                "a table within " + percent(q.flux_tolerance) +
                    " of the light field's flux by the exact, trapezoid and zonal rules (leave the "
                    "steps out to have them chosen)",
                found(g));
        return coverage(g);
    }
    FarFieldGrid g;
    for (const auto& [rung_c, rung_gamma] : far_field_step_ladder()) {
        const double cs = q.c_step_deg > 0 ? q.c_step_deg : rung_c,
                     gs = q.gamma_step_deg > 0 ? q.gamma_step_deg : rung_gamma;
        if (g.chosen && cs == g.c_step_deg && gs == g.gamma_step_deg) continue;  // a given step
        g = make(cs, gs);
        g.chosen = true;
        if (holds(g)) return coverage(g);
    }
    throw Error("no " + q.format + " grid of the ladder holds this beam's flux", {}, "grid",
                "a table within " + percent(q.flux_tolerance) +
                    " of the light field's flux by the exact, trapezoid and zonal rules",
                "at " + message_number(g.c_step_deg) + " x " + message_number(g.gamma_step_deg) +
                    " deg " + found(g));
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
    // By the exact rule, so that the fraction is what clamping adds to the written table's
    // table_flux: the trapezoid on I sin γ gives γ = 0 no weight, and the demo's signed
    // headlight is negative at nadir (behind its shield): 0.05% by the trapezoid, 0.19% added.
    ClampCost r;
    std::vector<double> negative(t.values.size()), positive(t.values.size());
    for (std::size_t i = 0; i < t.values.size(); ++i) {
        if (t.values[i] < 0) ++r.values;
        negative[i] = std::max(0.0, -t.values[i]), positive[i] = std::max(0.0, t.values[i]);
    }
    const double pos = table_flux(t.c_deg, t.gamma_deg, positive);
    r.flux_fraction = pos > 0 ? table_flux(t.c_deg, t.gamma_deg, negative) / pos : 0.0;
    return r;
}

}  // namespace nearfield

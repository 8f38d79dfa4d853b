// TM-25 ray files: the two real files in ../shared/data/tm25 read with their quirks, a light
// field exported to rays and read back, and a measured ray set imported into the basis
// through the virtual rig, its far field checked against the rays themselves.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "nearfield/converter.h"
#include "nearfield/emission.h"
#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/interchange/tm25.h"
#include "nearfield/qmc.h"
#include "nearfield/ray_projection.h"
#include "nearfield/rng.h"
#include "nearfield/simulator/ground_truth.h"
#include "nearfield/simulator/luminaire_factory.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/wall_map.h"
#include "support/converted.h"

using namespace nearfield;

namespace {
const std::string kData = std::string(NEARFIELD_SHARED_DIR) + "/data/tm25/";
const std::string kLed = kData + "rayfile_LERTDUW_S2WP_green_100k_20161013_IES_TM25.TM25RAY";
std::string tmp(const char* name) { return std::string(NEARFIELD_BINARY_DIR) + "/" + name; }
bool exists(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0;
}
// Σ flux of the rays within `deg` of +z (and how many), straight from the file.
double flux_within(const Tm25RaySet& set, double deg, std::uint64_t* count = nullptr) {
    const double c = std::cos(deg * M_PI / 180);
    double f = 0;
    std::uint64_t n = 0;
    for (std::size_t i = 0; i < set.n_rays; ++i) {
        const float* v = set.ray(i);
        if (v[5] > c * std::sqrt(double(v[3]) * v[3] + double(v[4]) * v[4] + double(v[5]) * v[5]))
            f += set.flux(i), ++n;
    }
    if (count) *count = n;
    return f;
}

}  // namespace

TEST_CASE("tm25: the vendor's LED ray file and the tool-written cylinder read, quirks included",
          "[interchange][tm25]") {
    if (!exists(kLed))
        FAIL("the shared TM-25 files are missing: " << kData
                                                    << " (see ../shared/data/tm25/README.md)");
    const Tm25RaySet led = read_tm25(kLed);
    CHECK(led.n_rays == 100000u);
    CHECK(led.creation_method == 1);           // measured
    CHECK(led.spectrum_type == 3);             // spectral table
    CHECK(led.data_offset == 36992u);          // the spectral block is padded to 32 bytes
    CHECK(led.date == "2016-10-13 14:07:45");  // not ISO 8601, kept as written
    CHECK(led.has_luminous);
    CHECK_FALSE(led.has_radiant);
    CHECK((std::isnan(led.wavelength_nm) || led.wavelength_nm == 0));  // unused: a signalling NaN
    double sum = 0;
    std::size_t backwards = 0;
    for (std::size_t i = 0; i < led.n_rays; ++i) {
        sum += led.flux(i);
        backwards += led.ray(i)[5] < 0;
        // Directions are unit vectors (float32: 1e-6).
        const float* v = led.ray(i);
        REQUIRE(std::sqrt(double(v[3]) * v[3] + double(v[4]) * v[4] + double(v[5]) * v[5]) ==
                Approx(1.0).epsilon(1e-5));
    }
    CHECK(backwards > 0);  // some rays have k_z < 0
    // Equal flux per ray, summing to the header's 337 lm (float32 sums: 1e-4).
    CHECK(sum == Approx(337.0).epsilon(1e-4));
    CHECK(led.flux(0) == Approx(led.flux(99999)).epsilon(1e-6));
    const Tm25RaySet cyl = read_tm25(kData + "Cyl10k.1.tm25ray");
    CHECK(cyl.n_rays == 10000u);
    CHECK(cyl.data_offset == 36288u);  // no spectral tables
    // Bad files: named, with the TM-25 clause.
    CHECK_THROWS_WITH(read_tm25(kData + "README.md"),
                      Catch::Contains("4.7.1.1 file type") && Catch::Contains("'TM25'"));
    {
        std::ifstream in(kLed, std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::ofstream(tmp("truncated.tm25ray"), std::ios::binary)
            .write(bytes.data(), std::streamsize(bytes.size() / 2));
    }
    CHECK_THROWS_WITH(read_tm25(tmp("truncated.tm25ray")),
                      Catch::Contains("4.7.1.6 number of rays") && Catch::Contains("100000 rays"));
    // Hostile headers, each a copy of the LED file with one field changed.
    std::string bytes;
    {
        std::ifstream in(kLed, std::ios::binary);
        bytes.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }
    auto patched = [&](const char* name, std::size_t at, const void* v, std::size_t n) {
        std::string b = bytes;
        std::memcpy(&b[at], v, n);
        std::ofstream(tmp(name), std::ios::binary).write(b.data(), std::streamsize(b.size()));
        return tmp(name);
    };
    // n_rays·items·4 wraps modulo 2^64 for n_rays = 2^62 + 1 (with 7 items, 4·7·(2^62+1) ≡ 28):
    // the old check passed and the read overran. Refused by division, naming the count.
    const std::uint64_t wrap = (std::uint64_t(1) << 62) + 1;
    CHECK_THROWS_WITH(read_tm25(patched("wrap.tm25ray", 20, &wrap, 8)),
                      Catch::Contains("shorter than the header says") &&
                          Catch::Contains(std::to_string(wrap) + " rays"));
    // The header's total flux against the rays': 1 lm declared over 337 lm of rays is
    // reported by name (the rays' sum is what the set carries); the original is silent.
    const float one = 1.0f;
    const Tm25RaySet lied = read_tm25(patched("flux.tm25ray", 12, &one, 4));
    REQUIRE(lied.warnings.size() == 1);
    CHECK_THAT(lied.warnings[0], Catch::Contains("4.7.1.4") && Catch::Contains("is 1 lm") &&
                                     Catch::Contains("sum to 337"));
    CHECK(lied.rays_flux == Approx(337.0).epsilon(1e-4));
    CHECK(read_tm25(kLed).warnings.empty());
}

TEST_CASE("tm25: any number of rays exported from a light field, read back",
          "[interchange][tm25][threads]") {
    const LightField lf = nearfield_test::converted(*make_disk(0.05, 1.0));
    const std::uint64_t n = 50'000;
    // The exact dual is signed: refused by name, written only when asked for.
    REQUIRE(lf.min_coefficient() < 0);
    CHECK_THROWS_WITH(export_tm25(lf, tmp("disk-refused.tm25ray"), n, 7),
                      Catch::Contains("signed light field") && Catch::Contains("--nonnegative") &&
                          Catch::Contains("min coefficient"));
    CHECK_FALSE(exists(tmp("disk-refused.tm25ray")));
    const Tm25RaySet w = export_tm25(lf, tmp("disk.tm25ray"), n, 7, "nearfield light field", true);
    const Tm25RaySet r = read_tm25(tmp("disk.tm25ray"));
    REQUIRE(r.n_rays == n);
    CHECK(r.has_radiant);
    CHECK(r.items == 7);
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sum += r.flux(i);
        CHECK(r.ray(i)[2] ==
              Approx(300.0).epsilon(1e-6));  // every ray starts on S, 0.30 m = 300 mm
        CHECK(r.ray(i)[0] == w.ray(i)[0]);
        CHECK(r.flux(i) == r.flux(0));  // equal flux per ray
    }
    // The rays carry the positive part of the light field: more than its signed flux, less
    // than the |L| flux; and the same as an independent estimate of it (another seed, 10^6
    // draws: the acceptance rates differ by binomial noise, ~0.3%; 1.5%).
    const EmissionSampler es(lf);
    CHECK(sum > lf.flux());
    CHECK(sum < es.abs_flux());
    const PositiveSampler ps(lf);
    Rng rng(99);
    Photon ph;
    for (int i = 0; i < 1'000'000; ++i) ps.sample(rng, ph);
    CHECK(sum == Approx(ps.positive_flux()).epsilon(0.015));
    CHECK(r.name == "nearfield light field");
}

TEST_CASE("tm25: the measured LED imported into the basis keeps the rays' flux in cones",
          "[interchange][tm25][e2e]") {
    if (!exists(kLed)) FAIL("the shared TM-25 files are missing: " << kData);
    const Tm25RaySet led = read_tm25(kLed);
    const auto lum = make_ray_file_luminaire(led, kLed);
    CHECK(lum->photometric());
    CHECK(lum->radius() < 0.005);  // a 4 mm chip
    const std::string dir = tmp("tm25-led");
    simulate_planar(*lum, planar_preset("small", *lum), dir);
    const ConvertReport rep = convert_acquisition(dir + "/manifest.json", dir + "/led.nfl");
    CHECK(rep.roundtrip_residual < 1e-12);
    const LightField lf = LightField::load(dir + "/led.nfl");
    CHECK(lf.header().units == Units::Photometric);
    // Flux within cones around the axis: from the imported light field's far field against
    // the sum over the file's rays by direction. The cone of 15° holds ~6,000 of the 10^5
    // rays (1.3% Poisson noise); the basis' aliasing of a near-point source adds ~1% after
    // integration over the cone (the point-source tests): 4%.
    for (double deg : {10.0, 15.0}) {
        const double rays = flux_within(led, deg);
        const double field = flux_in_cone(lf, {0, 0, 1}, deg);
        WARN("cone " << deg << " deg: light field " << field << " lm, rays " << rays << " lm");
        CHECK(field == Approx(rays).epsilon(0.04));
    }
}

TEST_CASE(
    "tm25: imported directly (the rays projected onto the basis, no rig), the LED keeps its flux "
    "in cones",
    "[interchange][tm25][e2e]") {
    if (!exists(kLed)) FAIL("the shared TM-25 files are missing: " << kData);
    const Tm25RaySet led = read_tm25(kLed);
    // 45° around +z (the default): the rays there, no more, are in the file.
    const RayProjectionReport rep = import_tm25(kLed, tmp("led-direct.nfl"));
    CHECK(rep.rays == 100000);
    CHECK(rep.photometric);
    std::uint64_t n_inside = 0;
    const double inside = flux_within(led, 45.0, &n_inside);
    CHECK(rep.used == n_inside);
    CHECK(rep.flux_used == Approx(inside).epsilon(1e-9));
    // The projection keeps the flux: Σ L h⁴ = Σ flux·(G⁻¹ applied to the functions' integrals),
    // equal to the rays' flux where the basis is complete around them (two functions of
    // margin): measured 179.935 of 180.0 lm, 0.04%: 0.2%.
    CHECK(rep.flux == Approx(rep.flux_used).epsilon(0.002));
    const LightField lf = LightField::load(tmp("led-direct.nfl"));
    CHECK(lf.header().units == Units::Photometric);
    // Flux in cones, as the rig import above (same tolerance and reasons).
    for (double deg : {10.0, 15.0, 30.0}) {
        const double rays = flux_within(led, deg);
        const double field = flux_in_cone(lf, {0, 0, 1}, deg);
        WARN("direct import, cone " << deg << " deg: light field " << field << " lm, rays " << rays
                                    << " lm");
        CHECK(field == Approx(rays).epsilon(0.04));
    }
    // Bad settings are named.
    RayProjectionSettings bad;
    bad.half_angle_deg = 95;
    CHECK_THROWS_WITH(import_tm25(kLed, tmp("bad.nfl"), bad), Catch::Contains("half_angle_deg"));
    bad = {};
    bad.s_z_m = 0.30;
    bad.m_z_m = 0.1;
    CHECK_THROWS_WITH(import_tm25(kLed, tmp("bad.nfl"), bad), Catch::Contains("s_z_m"));
    bad = {};
    bad.s_z_m = -0.1;  // 0 is "from the rays"; a plane behind the origin is refused
    CHECK_THROWS_WITH(import_tm25(kLed, tmp("bad.nfl"), bad), Catch::Contains("0 < S < M"));
    bad = {};
    bad.s_spacing_m = NAN;
    CHECK_THROWS_WITH(import_tm25(kLed, tmp("bad.nfl"), bad), Catch::Contains("spacing"));
}

TEST_CASE(
    "ray projection: the disk's rays put into the basis directly give its walls within 1% of the "
    "closed form",
    "[interchange][e2e]") {
    // 4·10^7 quasi-random rays of the Lambertian disk (as the rig simulates), made on demand
    // and projected with the small preset's planes and spacings: the same L² projection as
    // the rig's conversion, of the rays themselves (no filter sums, no pixels).
    const auto disk = make_disk(0.05, 1.0);
    const std::uint64_t N = 40'000'000;
    const KroneckerSequence qmc(1, disk->dimensions());
    RayProjectionSettings s;
    s.half_angle_deg = 40;
    const RayProjectionReport rep = project_rays(
        N,
        [&](std::uint64_t i, FluxRay& f) {
            double x[32];
            qmc.point(i, x);
            Ray r;
            if (!disk->emit(x, r)) return false;
            f = {r.origin, r.direction, disk->flux() / double(N)};
            return true;
        },
        tmp("disk-direct.nfl"), s);
    const LightField lf = LightField::load(tmp("disk-direct.nfl"));
    for (double D : {1.2, 3.0}) {
        WallMap w = make_wall(D, 30.0, 61);
        w.values = lf.wall_irradiance(D, w.xs(), w.ys());
        const WallError e = compare_walls(w, disk_closed_form_wall(w, 0.05, 1.0), 14.0);
        WARN("disk, direct ray projection ("
             << rep.counts[0] << " x " << rep.counts[1] << " x " << rep.counts[2] << " x "
             << rep.counts[3] << "): D = " << D << " m: RMS " << 100 * e.rms_rel_peak << "%, max "
             << 100 * e.max_rel_peak << "% of the peak");
        CHECK(e.rms_rel_peak < 0.01);
    }
}

TEST_CASE(
    "ray projection: a default import chooses S from the rays, and the LED's 0.5 m wall follows "
    "its rays",
    "[interchange][tm25][e2e]") {
    // Issue 13: the LED (origins within 6.3 mm) imported with S fixed at 0.30 m and 45.5 mm
    // spacing showed a lattice of blobs on a wall at 0.5 m (+43% peak). The default import
    // now puts S just in front of the origins with a sixth of their extent as spacing
    // (auto_s_plane: 1.6 mm, 1.05 mm). Reference: a direct splat of the file's rays (10^7
    // draws from its 10^5 rays, as the CLI's ground truth does; a second seed differs by
    // 0.09% RMS), both walls averaged over 3° blocks (12 x 12 pixels of 0.25°): a finer
    // splat shows the set's own angular lattice of rays, which no smooth basis can follow.
    // Bounds: lit-region RMS <= 3% of the peak (the acceptance; measured 2.76%) and
    // the peak within 5% (1.008); the old fixed plane measured 43% and 2.2 and must stay
    // far outside, so that the test can tell the two apart.
    if (!exists(kLed)) FAIL("the shared TM-25 files are missing: " << kData);
    const Tm25RaySet set = read_tm25(kLed);
    const auto splat = make_ray_file_luminaire(set, kLed);
    const WallMap grid = make_wall(0.5, WallWindow{-30, -30, 30, 30, 0.25});
    const WallMap reference = bin_wall(ground_truth_on_walls(*splat, {grid}, 10'000'000)[0], 12);
    auto wall_of = [&](const RayProjectionSettings& s, const char* name) {
        const RayProjectionReport rep = import_tm25(kLed, tmp(name), s);
        const LightField lf = LightField::load(tmp(name));
        WallMap w = grid;
        w.values = lf.wall_irradiance(0.5, w.xs(), w.ys());
        return std::make_pair(rep, compare_walls(bin_wall(w, 12), reference, 30.0));
    };
    const auto [rep, e] = wall_of({}, "led-auto.nfl");
    WARN("LED, default import: S at "
         << rep.s_z_m << " m, spacing " << rep.s_spacing_m << " m (origins " << rep.origin_extent_m
         << " m across): 0.5 m wall, 3 deg blocks: lit RMS " << 100 * e.rms_lit << "%, peak ratio "
         << e.peak_ratio);
    CHECK(rep.origin_extent_m == Approx(0.00632).epsilon(0.01));
    CHECK(rep.s_spacing_m == Approx(rep.origin_extent_m / 6).epsilon(1e-12));
    CHECK(e.rms_lit <= 0.03);
    CHECK(e.peak_ratio == Approx(1.0).margin(0.05));
    RayProjectionSettings fixed;
    fixed.s_z_m = 0.30;
    fixed.s_spacing_m = 0.0455;
    const auto [rep_fixed, e_fixed] = wall_of(fixed, "led-fixed.nfl");
    WARN("LED, S fixed at 0.30 m, 45.5 mm: lit RMS " << 100 * e_fixed.rms_lit << "%, peak ratio "
                                                     << e_fixed.peak_ratio);
    CHECK(rep_fixed.origin_extent_m == 0);  // nothing was chosen from the rays
    CHECK(e_fixed.rms_lit > 0.2);
    CHECK(e_fixed.peak_ratio > 1.5);
}

TEST_CASE(
    "ray projection: the LED imported non-negative follows its rays as closely as the exact "
    "import at 0.5 and 1.0 m",
    "[interchange][tm25][e2e][nonnegative]") {
    // Issue 30: `import --nonnegative` of the green LED against the same direct splat of its
    // rays as the test above (10^7 draws, 3° blocks), at 0.5 and 1.0 m. Measured: exact
    // 2.758% / 2.748% lit RMS, peak 1.0083 / 0.9893; non-negative (RL, all axes refined,
    // 20 iterations) 2.720% / 2.706%, peak 1.0088 / 0.9903. Bounds: the non-negative file's
    // RMS within 1.05× the exact's (the splat's own noise, 0.09% RMS between seeds, is the
    // scale of a real difference) and its peak within 1% of the exact's; c ≥ 0 and the
    // exact import's flux within 1e-4 (float32 sums).
    if (!exists(kLed)) FAIL("the shared TM-25 files are missing: " << kData);
    const Tm25RaySet set = read_tm25(kLed);
    const auto splat = make_ray_file_luminaire(set, kLed);
    const std::vector<WallMap> grids = {make_wall(0.5, WallWindow{-30, -30, 30, 30, 0.25}),
                                        make_wall(1.0, WallWindow{-30, -30, 30, 30, 0.25})};
    const std::vector<WallMap> truth = ground_truth_on_walls(*splat, grids, 10'000'000);
    RayProjectionSettings nn;
    nn.nonnegative = true;
    import_tm25(kLed, tmp("led-exact.nfl"), {});
    import_tm25(kLed, tmp("led-nonnegative.nfl"), nn);
    const LightField exact = LightField::load(tmp("led-exact.nfl"));
    const LightField positive = LightField::load(tmp("led-nonnegative.nfl"));
    CHECK(positive.min_coefficient() >= 0.0);
    CHECK(positive.flux() == Approx(exact.flux()).epsilon(1e-4));
    for (std::size_t i = 0; i < grids.size(); ++i) {
        const double D = grids[i].distance_m;
        auto error_of = [&](const LightField& lf) {
            WallMap w = grids[i];
            w.values = lf.wall_irradiance(D, w.xs(), w.ys());
            return compare_walls(bin_wall(w, 12), bin_wall(truth[i], 12), 30.0);
        };
        const WallError e = error_of(exact), p = error_of(positive);
        WARN("LED at " << D << " m, 3 deg blocks: exact lit RMS " << 100 * e.rms_lit
                       << "%, peak ratio " << e.peak_ratio << "; non-negative " << 100 * p.rms_lit
                       << "%, " << p.peak_ratio);
        CHECK(p.rms_lit <= 1.05 * e.rms_lit);
        CHECK(p.peak_ratio == Approx(e.peak_ratio).epsilon(0.01));
    }
}

TEST_CASE(
    "ray projection: S chosen from rays ignores non-finite and unusable rays, and refuses a "
    "non-finite extent",
    "[interchange][hard]") {
    // Rays with a NaN or infinite origin, a NaN flux, a zero or backward direction must not
    // move the chosen plane (they are not projected either); the rest, within 2 mm of the
    // axis at z <= 1 mm, give S at 1 mm + max(4 mm / 4, 1 mm) = 2 mm and a 4/6 mm spacing.
    std::vector<FluxRay> rays;
    for (int i = 0; i < 2000; ++i) {
        const double a = 2 * M_PI * i / 2000.0;
        rays.push_back({{0.002 * std::cos(a), 0.002 * std::sin(a), 0.001 * (i % 2)},
                        {0.1 * std::cos(3 * a), 0.1 * std::sin(3 * a), 1},
                        1e-3});
    }
    rays.push_back({{NAN, 0, 0}, {0, 0, 1}, 1e-3});
    rays.push_back({{INFINITY, 0, 0}, {0, 0, 1}, 1e-3});
    rays.push_back({{5, 5, 9}, {0, 0, 1}, NAN});
    rays.push_back({{5, 5, 9}, {0, 0, 0}, 1e-3});
    rays.push_back({{5, 5, 9}, {0, 0, -1}, 1e-3});
    const RayProjectionReport rep = project_rays(rays, tmp("hostile-rays.nfl"));
    CHECK(rep.used == 2000u);
    CHECK(rep.origin_extent_m == Approx(0.004).epsilon(1e-6));
    CHECK(rep.s_z_m == Approx(0.002).epsilon(1e-9));
    CHECK(rep.s_spacing_m == Approx(0.004 / 6).epsilon(1e-9));
    CHECK_THROWS_AS(auto_s_plane(NAN, 0.0), InvalidArgument);
    CHECK_THROWS_AS(auto_s_plane(0.01, INFINITY), InvalidArgument);
    CHECK_THROWS_AS(auto_s_plane(-1.0, 0.0), InvalidArgument);
    std::vector<FluxRay> none = {{{NAN, 0, 0}, {0, 0, 1}, 1.0}};
    CHECK_THROWS_WITH(project_rays(none, tmp("hostile-none.nfl")),
                      Catch::Contains("no ray travels towards +z"));
}

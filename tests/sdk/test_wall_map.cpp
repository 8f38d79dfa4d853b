// Wall maps: EXR round trip with their attributes, the signed difference map, the error
// measure, and clear errors.
#include <OpenImageIO/imageio.h>
#include <dirent.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "nearfield/error.h"
#include "nearfield/text_file.h"
#include "nearfield/wall_image.h"
#include "nearfield/wall_map.h"

using namespace nearfield;

namespace {
std::string tmp_dir(const char* name) {
    const std::string d = std::string(NEARFIELD_BINARY_DIR) + "/" + name;
    ::mkdir(d.c_str(), 0755);
    return d;
}
bool exists(const std::string& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0;
}
}  // namespace

TEST_CASE("wall map: EXR round trip keeps values (float32), distance and extent", "[wall_map]") {
    WallMap w = make_wall(1.2, 30.0, 31);
    // A 1:50,000 range with a negative pixel (signed photon estimates can dip below 0).
    for (std::size_t i = 0; i < w.values.size(); ++i)
        w.values[i] = 1e-5 + std::pow(double(i) / double(w.values.size()), 3);
    w.values[7] = -2e-4;
    const std::string dir = tmp_dir("wallmap-roundtrip");
    const std::string path = write_wall_map(dir, w, "test");
    CHECK(path == dir + "/wall_120cm.exr");
    CHECK(exists(dir + "/wall_120cm.png"));
    CHECK_FALSE(exists(dir + "/wall_120cm.tmp.exr"));
    const WallMap r = read_wall_map(path);
    CHECK(r.nx == 31);
    CHECK(r.ny == 31);
    CHECK(r.distance_m == Approx(1.2).epsilon(1e-7));  // stored as float
    CHECK(r.extent_m[2] == Approx(1.2 * std::tan(M_PI / 6)).epsilon(1e-7));
    // float32 storage: relative 2^-24.
    for (std::size_t i = 0; i < w.values.size(); ++i)
        CHECK(r.values[i] == Approx(w.values[i]).epsilon(1e-7));
}

TEST_CASE("wall map: the difference map holds a - b, signed, and compare_walls measures it",
          "[wall_map]") {
    WallMap a = make_wall(3.0, 30.0, 21), b = a;
    const auto xs = a.xs(), ys = a.ys();
    for (int y = 0; y < a.ny; ++y)
        for (int x = 0; x < a.nx; ++x) {
            const double r2 =
                xs[std::size_t(x)] * xs[std::size_t(x)] + ys[std::size_t(y)] * ys[std::size_t(y)];
            b.values[std::size_t(y * a.nx + x)] = std::exp(-r2);
            a.values[std::size_t(y * a.nx + x)] = std::exp(-r2) + (x < a.nx / 2 ? 0.01 : -0.01);
        }
    const std::string dir = tmp_dir("wallmap-difference");
    const std::string path = write_difference_map(dir, a, b, "a - b");
    CHECK(path == dir + "/wall_300cm_difference.exr");
    CHECK(exists(dir + "/wall_300cm_difference.png"));
    const WallMap d = read_wall_map(path);
    CHECK(d.values[0] == Approx(0.01).epsilon(1e-5));
    CHECK(d.values[std::size_t(a.nx - 1)] == Approx(-0.01).epsilon(1e-5));
    // ±0.01 everywhere against a peak of exp(-min r²) ≈ 1 (the centre pixel is at r = 0):
    // RMS and max 1% of the peak, exactly (every pixel differs by the same magnitude).
    const WallError e = compare_walls(a, b, 30.0);
    CHECK(e.peak == Approx(1.0).epsilon(1e-12));
    CHECK(e.rms_rel_peak == Approx(0.01).epsilon(1e-9));
    CHECK(e.max_rel_peak == Approx(0.01).epsilon(1e-9));
    WallMap other = make_wall(3.0, 30.0, 22);
    CHECK_THROWS_WITH(write_difference_map(dir, a, other),
                      Catch::Contains("two walls on the same pixel grid"));
}

TEST_CASE("wall map: bad input gets a clear error", "[wall_map]") {
    CHECK_THROWS_WITH(make_wall(0.0), Catch::Contains("a finite distance > 0 m"));
    CHECK_THROWS_WITH(make_wall(NAN), Catch::Contains("a finite distance > 0 m"));
    CHECK_THROWS_WITH(make_wall(1.0, 30.0, 1), Catch::Contains("2…8192"));
    // compare_walls: a NaN half angle, and a reference dark over the region (0/0 printed
    // "RMS nan%" in `compare` and in render's near - far line; found by tests/cli/sweep.py).
    WallMap dark = make_wall(1.0, 30.0, 4), lit = dark;
    CHECK_THROWS_WITH(compare_walls(dark, dark, NAN), Catch::Contains("field 'half angle'"));
    CHECK_THROWS_WITH(compare_walls(dark, dark, 90.0), Catch::Contains("found 90"));
    const WallError both_dark = compare_walls(dark, dark, 14.0);
    CHECK(both_dark.rms_rel_peak == 0.0);
    CHECK(both_dark.max_rel_peak == 0.0);
    for (double& v : lit.values) v = 2.0;
    const WallError lit_on_dark = compare_walls(lit, dark, 80.0);
    CHECK(lit_on_dark.rms_rel_peak == 1.0);
    CHECK(lit_on_dark.max_rel_peak == 1.0);
    // A NaN or 90° half angle made a wall of NaN or infinite extent (issue 33).
    CHECK_THROWS_WITH(make_wall(1.0, NAN),
                      "field 'wall half angle': invalid argument: expected an angle in (0, 80] "
                      "deg, found nan");
    CHECK_THROWS_WITH(make_wall(1.0, 90.0), Catch::Contains("found 90"));
    CHECK_THROWS_WITH(make_wall(1.0, -5.0), Catch::Contains("found -5"));
    CHECK_THROWS_WITH(read_wall_map(tmp_dir("wallmap-missing") + "/none.exr"),
                      Catch::Contains("none.exr"));
    // An EXR that is not a wall map (no nearfield.wall.* attributes).
    CHECK_THROWS_WITH(read_wall_map(std::string(NEARFIELD_SOURCE_DIR) +
                                    "/tests/data/corrupt/bitflip_last_coefficient.nfl"),
                      Catch::Contains("not a wall map"));
    // A wall map whose header claims 2·10⁵ × 2·10⁵ pixels (its data window forged in a
    // small valid file): a clear error naming the file, never the 640 GB its pixels would
    // take asked for (std::bad_alloc) — OpenEXR refuses its short line-offset table when it
    // opens it; read_wall_map's own size check (the data window against the array limit)
    // is the guard behind it, for a file whose table is whole.
    {
        const std::string d = tmp_dir("wallmap-forged");
        WallMap small = make_wall(1.0, 30.0, 8);
        write_wall_map(d, small);  // d/wall_100cm.exr
        std::ifstream in(d + "/wall_100cm.exr", std::ios::binary);
        std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const std::string key = std::string("dataWindow") + '\0' + "box2i" + '\0';
        const std::size_t at = bytes.find(key);
        REQUIRE(at != std::string::npos);
        const std::size_t box = at + key.size() + 4;  // after the attribute's size (int32)
        const std::int32_t big = 199999;
        std::memcpy(&bytes[box + 8], &big, 4);   // xMax
        std::memcpy(&bytes[box + 12], &big, 4);  // yMax
        std::ofstream(d + "/forged.exr", std::ios::binary) << bytes;
        CHECK_THROWS_AS(read_wall_map(d + "/forged.exr"), Error);
        CHECK_THROWS_WITH(read_wall_map(d + "/forged.exr"), Catch::Contains("forged.exr"));
    }
    // Writing into a folder that does not exist: an error, nothing left behind.
    WallMap w = make_wall(1.0, 30.0, 4);
    CHECK_THROWS_WITH(write_wall_map("/nonexistent-nearfield-dir", w),
                      Catch::Contains("nonexistent-nearfield-dir"));
}

TEST_CASE("output files: concurrent writers of one path leave one whole file and no temporaries",
          "[wall_map][atomic][threads]") {
    // Regression: a fixed ".tmp" name let two concurrent `export --tm25` runs to one path
    // report success for data that was not what landed. Eight writers of 200 kB each: the
    // file is exactly one of them, and the folder holds nothing else.
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/atomic-writers";
    REQUIRE(std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str()) == 0);
    const std::string path = dir + "/out.csv";
    std::vector<std::thread> pool;
    for (int t = 0; t < 8; ++t)
        pool.emplace_back([&, t] {
            write_text_file(path,
                            [&](std::ostream& o) { o << std::string(200000, char('a' + t)); });
        });
    for (auto& th : pool) th.join();
    std::ifstream in(path);
    const std::string got((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    REQUIRE(got.size() == 200000u);
    CHECK(got == std::string(200000, got[0]));
    std::size_t entries = 0;
    if (DIR* d = ::opendir(dir.c_str())) {
        while (const dirent* e = ::readdir(d)) entries += e->d_name[0] != '.';
        ::closedir(d);
    }
    CHECK(entries == 1u);
    // An image the same way: the wall map's PNG lands whole (OpenImageIO reads it back).
    WallMap w = make_wall(1.0, 10.0, 9);
    for (std::size_t i = 0; i < w.values.size(); ++i) w.values[i] = 1.0 + double(i);
    write_false_colour_png(dir + "/w.png", w);
    auto png = OIIO::ImageInput::open(dir + "/w.png");
    REQUIRE(png);
    CHECK(png->spec().width == 9);
}

namespace {

// A low beam on a wall at 25 m: bright below the cut-off at vertical angle b0, falling as
// a logistic of width w (degrees) above it, a Gaussian across; 0.05° pixels vertically.
WallMap low_beam(double b0, double w) {
    WallMap m;
    m.distance_m = 25;
    m.nx = 61;
    m.ny = 201;
    const double hx = 25 * std::tan(10 * M_PI / 180), hy = 25 * std::tan(5 * M_PI / 180);
    m.extent_m = {-hx, -hy, hx, hy};
    m.values.resize(std::size_t(m.nx * m.ny));
    const auto xs = m.xs(), ys = m.ys();
    for (int iy = 0; iy < m.ny; ++iy)
        for (int ix = 0; ix < m.nx; ++ix) {
            const double a = std::atan2(xs[std::size_t(ix)], 25) * 180 / M_PI,
                         b = std::atan2(ys[std::size_t(iy)], 25) * 180 / M_PI;
            m.values[std::size_t(iy * m.nx + ix)] = 1000 * std::exp(-a * a / 50) *
                                                    std::exp(-(b + 1) * (b + 1) / 8) /
                                                    (1 + std::exp((b - b0) / w));
        }
    return m;
}

}  // namespace

TEST_CASE("cut-off: a shifted cut-off moves by the shift, a blurred one is less sharp",
          "[wall_map][cutoff]") {
    // Constructed walls (issue 13's acceptance): the position follows a shift of the pattern
    // within a fifth of a pixel (0.01 deg of 0.05 deg pixels); doubling the logistic's width
    // halves the steepest log-slope (G ~ 0.1 / (w ln 10) far above the step) within 15%.
    const WallMap sharp = low_beam(-0.57, 0.08), shifted = low_beam(-0.27, 0.08),
                  blurred = low_beam(-0.57, 0.16);
    for (double x : {-2.5, 0.0, 2.5}) {
        INFO("line at " << x << " deg");
        const CutOff c = find_cut_off(sharp, x), s = find_cut_off(shifted, x),
                     b = find_cut_off(blurred, x);
        REQUIRE(c.found);
        REQUIRE(s.found);
        REQUIRE(b.found);
        CHECK(c.position_deg > -0.57);  // above the step: where the light reaches the 1% floor
        CHECK(c.position_deg < 0.0);
        CHECK(s.position_deg - c.position_deg == Approx(0.30).margin(0.01));
        CHECK(c.sharpness == Approx(0.1 / (0.08 * std::log(10.0))).epsilon(0.15));
        CHECK(b.sharpness / c.sharpness == Approx(0.5).epsilon(0.15));
    }
    const CutOffComparison cmp = compare_cut_offs(shifted, sharp, {-2.5, 0.0, 2.5});
    CHECK(cmp.lines == 3);
    CHECK(cmp.max_position_error_deg == Approx(0.30).margin(0.01));
    CHECK(cmp.min_sharpness_ratio == Approx(1.0).epsilon(0.02));
    // A dark column has no cut-off; a bad floor is refused.
    WallMap dark = sharp;
    for (double& v : dark.values) v = 0;
    CHECK_FALSE(find_cut_off(dark, 0).found);
    CHECK_THROWS_AS(find_cut_off(sharp, 0, 0.0), InvalidArgument);
    CHECK_THROWS_AS(find_cut_off(sharp, NAN), InvalidArgument);
}

TEST_CASE("wall map: an angular window has square pixels of the asked angle and covers the window",
          "[wall_map]") {
    // At 25 m, -15..15 deg across and -12..5 deg up with 0.1 deg pixels: 25 tan 0.1° = 43.6 mm
    // pixels, 2 tan 15° / tan 0.1° = 307.05 -> 308 columns; the window is grown
    // symmetrically by less than one pixel to fit whole pixels.
    const WallMap w = make_wall(25.0, WallWindow{-15, -12, 15, 5, 0.1});
    const double pitch = 25 * std::tan(0.1 * M_PI / 180), deg = M_PI / 180;
    CHECK(w.nx == 308);
    CHECK(w.ny == int(std::ceil(25 * (std::tan(5 * deg) + std::tan(12 * deg)) / pitch - 1e-9)));
    CHECK((w.extent_m[2] - w.extent_m[0]) / w.nx == Approx(pitch).epsilon(1e-12));
    CHECK((w.extent_m[3] - w.extent_m[1]) / w.ny == Approx(pitch).epsilon(1e-12));
    CHECK(w.extent_m[0] <= 25 * std::tan(-15 * deg));
    CHECK(w.extent_m[0] > 25 * std::tan(-15 * deg) - pitch);
    CHECK(w.extent_m[3] >= 25 * std::tan(5 * deg));
    CHECK(w.extent_m[3] < 25 * std::tan(5 * deg) + pitch);
    CHECK(w.values.size() == std::size_t(w.nx) * std::size_t(w.ny));
    // Clear errors: an empty window, a pixel of 0, angles beyond ±80°, too many pixels.
    CHECK_THROWS_WITH(make_wall(25.0, WallWindow{5, -12, -5, 5, 0.1}),
                      Catch::Contains("x_min < x_max"));
    CHECK_THROWS_WITH(make_wall(25.0, WallWindow{-15, -12, 15, 5, 0.0}),
                      Catch::Contains("(0, 10] deg"));
    CHECK_THROWS_WITH(make_wall(25.0, WallWindow{-85, -12, 15, 5, 0.1}),
                      Catch::Contains("within ±80 deg"));
    CHECK_THROWS_WITH(make_wall(25.0, WallWindow{-60, -60, 60, 60, 0.01}),
                      Catch::Contains("at most 8192 pixels"));
    CHECK_THROWS_WITH(make_wall(25.0, WallWindow{-15, NAN, 15, 5, 0.1}),
                      Catch::Contains("within ±80 deg"));
}

TEST_CASE("wall map: the vertical profile runs bottom to top through the hot spot's column",
          "[wall_map][cutoff]") {
    // The constructed low beam: its brightest column is the Gaussian's centre (x = 0 within
    // half a pixel of 1/3 deg), and the profile holds that column's values, β increasing.
    const WallMap w = low_beam(-0.57, 0.08);
    const double x = hot_spot_x_deg(w);
    CHECK(std::fabs(x) < 0.5 * 20.0 / 61);
    const WallProfile p = vertical_profile(w, x);
    REQUIRE(p.beta_deg.size() == std::size_t(w.ny));
    REQUIRE(p.values.size() == std::size_t(w.ny));
    for (std::size_t i = 1; i < p.beta_deg.size(); ++i) CHECK(p.beta_deg[i] > p.beta_deg[i - 1]);
    const int ix = w.nx / 2;
    CHECK(p.values.front() == w.at(ix, w.ny - 1));
    CHECK(p.values.back() == w.at(ix, 0));
    CHECK(p.beta_deg.front() == Approx(-5).margin(0.05));
    CHECK(p.beta_deg.back() == Approx(5).margin(0.05));
    CHECK_THROWS_AS(vertical_profile(w, NAN), InvalidArgument);
}

TEST_CASE("wall map: the covered channel goes through the EXR, by name, and bins with the values",
          "[wall_map][coverage]") {
    WallMap w = make_wall(2.0, 30.0, 12);
    for (std::size_t i = 0; i < w.values.size(); ++i) w.values[i] = double(i);
    w.covered.assign(w.values.size(), 1.0f);
    for (std::size_t i = 0; i < 12; ++i) w.covered[i] = 0.0f;  // the top row: not measured
    w.covered[12] = 0.25f;
    const std::string dir = tmp_dir("wallmap-covered");
    const WallMap r = read_wall_map(write_wall_map(dir, w, "coverage"));
    REQUIRE(r.covered.size() == w.covered.size());
    for (std::size_t i = 0; i < w.values.size(); ++i) {
        CHECK(r.values[i] == Approx(w.values[i]).epsilon(1e-7));  // Y still read as Y
        CHECK(r.covered[i] == w.covered[i]);
    }
    const WallMap b = bin_wall(r, 2);
    REQUIRE(b.covered.size() == b.values.size());
    CHECK(b.covered[0] == Approx((0 + 0 + 0.25 + 1) / 4.0));  // rows 0-1, columns 0-1
    CHECK(b.values[0] == Approx((0 + 1 + 12 + 13) / 4.0));
    CHECK(b.covered[6] == 1.0f);  // rows 2-3: all measured
    // Hostile block sizes are refused, not read past the wall.
    CHECK_THROWS_AS(bin_wall(r, 0), InvalidArgument);
    CHECK_THROWS_AS(bin_wall(r, 13), InvalidArgument);
    CHECK(bin_wall(r, 12).values.size() == 1);
    // A map without the channel reads with covered empty (not known).
    w.covered.clear();
    const WallMap plain = read_wall_map(write_wall_map(tmp_dir("wallmap-plain"), w, "no coverage"));
    CHECK(plain.covered.empty());
}

TEST_CASE("wall map: compare_walls_covered leaves out what the test's file did not measure",
          "[wall_map][coverage]") {
    // A reference lit everywhere; the test equal to it where covered and 0 on a band it did
    // not measure (a screen too small for the wall). The full comparison counts the band as
    // error (RMS over the lit region well above 0); over the measured part it is exact, and
    // the band's lit pixels are counted.
    WallMap b = make_wall(2.0, 30.0, 20);
    for (std::size_t i = 0; i < b.values.size(); ++i) b.values[i] = 1.0 + 0.01 * double(i % 7);
    WallMap a = b;
    a.covered.assign(a.values.size(), 1.0f);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < a.nx; ++x) {
            const std::size_t i = std::size_t(y * a.nx + x);
            a.values[i] = 0.0;
            a.covered[i] = y < 2 ? 0.0f : 0.5f;
        }
    const WallError full = compare_walls(a, b, 30.0);
    CHECK(full.rms_lit > 0.3);
    int left = -1;
    const WallError part = compare_walls_covered(a, b, 30.0, 0.05, &left);
    CHECK(left == 4 * 20);
    CHECK(part.lit_pixels == 16 * 20);
    CHECK(part.rms_lit == 0.0);
    CHECK(part.peak_ratio == 1.0);
    WallMap none = b;
    CHECK_THROWS_WITH(compare_walls_covered(none, b, 30.0, 0.05),
                      Catch::Contains("covered channel"));
}

TEST_CASE("wall map: every function taking a map refuses one it cannot read, by member",
          "[wall_map][hostile]") {
    // A map of infinite values crashed the PNG writer (NaN colour levels indexed the
    // palette; the Python sweep, issue 33); a NaN distance was written into the EXR.
    const WallMap good = make_wall(1.0, 30.0, 4);
    WallMap w = good;
    w.values[5] = INFINITY;
    const std::string dir = tmp_dir("wallmap-hostile");
    CHECK_THROWS_WITH(write_wall_map(dir, w),
                      "field 'wall.values': invalid argument: expected finite values, found inf "
                      "at row 1, column 1");
    CHECK_THROWS_WITH(compare_walls(good, w, 20.0), Catch::Contains("field 'b.values'"));
    CHECK_THROWS_WITH(write_difference_map(dir, w, good), Catch::Contains("field 'a.values'"));
    CHECK_THROWS_WITH(find_cut_off(w, 0.0), Catch::Contains("field 'wall.values'"));
    CHECK_THROWS_WITH(hot_spot_x_deg(w), Catch::Contains("field 'wall.values'"));
    CHECK_THROWS_WITH(bin_wall(w, 2), Catch::Contains("field 'wall.values'"));
    CHECK_THROWS_WITH(vertical_profile(w, 0.0), Catch::Contains("field 'wall.values'"));
    w = good;
    w.distance_m = NAN;
    CHECK_THROWS_WITH(write_wall_map(dir, w),
                      Catch::Contains("field 'wall.distance_m'") && Catch::Contains("found nan"));
    w = good;
    w.extent_m[2] = w.extent_m[0];
    CHECK_THROWS_WITH(write_wall_map(dir, w), Catch::Contains("field 'wall.extent_m'"));
    w = good;
    w.units =
        "a\x01"
        "b";
    CHECK_THROWS_WITH(write_wall_map(dir, w),
                      Catch::Contains("field 'wall.units'") &&
                          Catch::Contains("expected 'radiometric' or 'photometric'"));
    w = good;
    w.values.pop_back();
    CHECK_THROWS_WITH(write_wall_map(dir, w), Catch::Contains("4 x 4, 15 values"));
    // The title goes into the EXR's header: no control characters.
    CHECK_THROWS_WITH(write_wall_map(dir, good, "a\nb"),
                      Catch::Contains("field 'title'") && Catch::Contains("character code 10"));
    CHECK_FALSE(exists(dir + "/wall_100cm.exr"));
}

TEST_CASE("wall map: a photometric map reads back photometric", "[wall_map]") {
    WallMap w = make_wall(1.0, 30.0, 4);
    w.units = "photometric";
    for (double& v : w.values) v = 1.0;
    const std::string exr = write_wall_map(tmp_dir("wallmap-units"), w);
    CHECK(read_wall_map(exr).units == "photometric");
    w.units = "radiometric";
    CHECK(read_wall_map(write_wall_map(tmp_dir("wallmap-units"), w)).units == "radiometric");
}

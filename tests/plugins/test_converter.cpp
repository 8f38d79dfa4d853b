// Converter: bad data gets a clear error naming file and place, and never a partial output.
#include <OpenImageIO/imageio.h>
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "nearfield/converter.h"
#include "nearfield/dual.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/light_field.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/wall_map.h"

using namespace nearfield;

namespace {

// A tiny acquisition of the point source: 5x5 positions, 60x50 pixels.
std::string tiny_acquisition(const std::string& name) {
    const auto p = make_point(1.0);
    PlanarRigSettings s = planar_preset("small", *p);
    s.grid = {5, 5};
    s.pixels = {60, 50};
    s.screen_spacing_m = 0.06;
    s.rays = 2'000'000;
    const std::string dir = std::string(NEARFIELD_BINARY_DIR) + "/conv-" + name;
    simulate_planar(*p, s, dir);
    return dir;
}

nlohmann::json load(const std::string& path) {
    std::ifstream f(path);
    return nlohmann::json::parse(f);
}
void save(const std::string& path, const nlohmann::json& j) { std::ofstream(path) << j.dump(2); }
bool exists(const std::string& p) {
    struct stat st;
    return ::stat(p.c_str(), &st) == 0;
}

void expect_failure(const std::string& dir, const std::string& message) {
    const std::string out = dir + "/out.nfl";
    std::remove(out.c_str());
    INFO(dir);
    CHECK_THROWS_WITH(convert_acquisition(dir + "/manifest.json", out), Catch::Contains(message));
    CHECK_FALSE(exists(out));  // nothing written, not even a partial file
}

void write_float_image(const std::string& path, int w, int h, float value, int nan_at = -1) {
    std::vector<float> px(std::size_t(w) * std::size_t(h), value);
    if (nan_at >= 0) px[std::size_t(nan_at)] = NAN;
    OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
    auto o = OIIO::ImageOutput::create(path);
    REQUIRE(o);
    REQUIRE(o->open(path, spec));
    REQUIRE(o->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    o->close();
}

}  // namespace

TEST_CASE("converter: a point source converts, round trip to round-off, flux accounted",
          "[converter][threads]") {
    const std::string dir = tiny_acquisition("ok");
    const ConvertReport r = convert_acquisition(dir + "/manifest.json", dir + "/out.nfl");
    CHECK(r.roundtrip_residual < 1e-12);
    CHECK(r.images == 25);
    CHECK(std::isfinite(r.flux));
    CHECK(r.flux > 0);
    const LightField lf = LightField::load(dir + "/out.nfl");
    CHECK(lf.header().provenance.dual_method == "exact");
    CHECK(lf.header().provenance.manifest_hash.rfind("fnv1a64:", 0) == 0);
}

TEST_CASE(
    "converter: degrees 0..9 of the filter and the screen basis convert, the round trip to "
    "round-off",
    "[converter][hard]") {
    // The images are the rig's (degree 2 filters); read as inner products with degree-p
    // filters they are still measurements the dual must reproduce exactly: re-filtering
    // the reconstruction gives them back. Degree 9 with 5 functions per axis is the
    // narrowest case the manifest allows (support wider than the grid).
    const std::string dir = tiny_acquisition("degrees");
    const nlohmann::json good = load(dir + "/manifest.json");
    for (int p = 0; p <= 9; ++p) {
        nlohmann::json j = good;
        j["filter"]["degree"] = p;
        j["reconstruction"]["degree"] = 9 - p;
        save(dir + "/manifest.json", j);
        INFO("filter degree " << p << ", screen degree " << 9 - p);
        const ConvertReport r = convert_acquisition(dir + "/manifest.json", dir + "/out.nfl");
        CHECK(r.roundtrip_residual < 1e-10);
        CHECK(std::isfinite(r.flux));
        const LightField lf = LightField::load(dir + "/out.nfl");
        CHECK(lf.header().basis_s.degree == p);
        CHECK(lf.header().basis_m.degree == 9 - p);
        CHECK(std::isfinite(lf.radiance({{0, 0, 0}, {0.01, 0.02, 1}})));
    }
    save(dir + "/manifest.json", good);
}

TEST_CASE("converter: a missing image is named, nothing is written", "[converter][bad-data]") {
    const std::string dir = tiny_acquisition("missing");
    std::remove((dir + "/img_2_3.exr").c_str());
    expect_failure(dir, "img_2_3.exr");
}

TEST_CASE("converter: a wrong image size is named with both sizes", "[converter][bad-data]") {
    const std::string dir = tiny_acquisition("size");
    write_float_image(dir + "/img_1_1.exr", 30, 50, 1.0f);
    expect_failure(dir,
                   "img_1_1.exr': field 'pixels': image size differs from the manifest: expected "
                   "60x50, found 30x50");
}

TEST_CASE("converter: NaN pixels are counted and located", "[converter][bad-data][hard]") {
    const std::string dir = tiny_acquisition("nan");
    write_float_image(dir + "/img_0_4.exr", 60, 50, 1.0f, 61);
    expect_failure(dir,
                   "image has non-finite pixels: expected finite values, found 1 NaN/Inf, first at "
                   "(x, y) = (1, 1)");
}

TEST_CASE("converter: an empty (all-zero) image is data, not an error", "[converter][hard]") {
    const std::string dir = tiny_acquisition("zero");
    write_float_image(dir + "/img_0_0.exr", 60, 50, 0.0f);
    CHECK_NOTHROW(convert_acquisition(dir + "/manifest.json", dir + "/out.nfl"));
}

TEST_CASE("converter: an acquisition of black images only is refused, nothing written",
          "[converter][bad-data][hard]") {
    // A rig that traced no rays once gave a light field of flux 0 (issue 33).
    const std::string dir = tiny_acquisition("black");
    for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j)
            write_float_image(dir + "/img_" + std::to_string(i) + "_" + std::to_string(j) + ".exr",
                              60, 50, 0.0f);
    expect_failure(dir,
                   "the acquisition holds no light: expected some light: a pixel above 0 in "
                   "some image, found every pixel 0 or below in all 25 images");
}

TEST_CASE("converter: duplicate, missing and out-of-grid indices in the manifest",
          "[converter][bad-data]") {
    const std::string dir = tiny_acquisition("manifest");
    const nlohmann::json good = load(dir + "/manifest.json");
    nlohmann::json j = good;
    j["images"][3]["index"] = j["images"][4]["index"];
    save(dir + "/manifest.json", j);
    expect_failure(dir,
                   "field 'images[4].index': invalid manifest: expected each grid index once, "
                   "found a duplicate [0,4]");
    j = good;
    j["images"].erase(7);
    save(dir + "/manifest.json", j);
    expect_failure(dir, "expected 25 images (one per grid position), found 24, missing [1,2]");
    j = good;
    j["images"][0]["index"] = {9, 0};
    save(dir + "/manifest.json", j);
    expect_failure(
        dir, "field 'images[0].index': invalid manifest: expected inside the filter grid 5x5");
    j = good;
    j["geometry"]["screen_z_m"] = 0.1;
    save(dir + "/manifest.json", j);
    expect_failure(dir, "field 'geometry.screen_z_m'");
    j = good;
    j["images"][2]["exposure_s"] = -1;
    save(dir + "/manifest.json", j);
    expect_failure(
        dir,
        "field 'images[2].exposure_s': invalid manifest: expected a finite number > 0, found -1");
    std::ofstream(dir + "/manifest.json") << "{ not json";
    expect_failure(dir, "manifest is not valid JSON");
}

TEST_CASE("converter: K-tap duals approach the exact conversion as K grows", "[converter][taps]") {
    const std::string dir = tiny_acquisition("taps");
    convert_acquisition(dir + "/manifest.json", dir + "/exact.nfl");
    const LightField exact = LightField::load(dir + "/exact.nfl");
    const auto ref = exact.wall_irradiance(1.2, {0.0, 0.1, 0.2}, {0.0, -0.1});
    double prev = 1e30;
    for (int k : {5, 9, 14, 21}) {
        ConvertOptions o;
        o.dual = "taps=" + std::to_string(k);
        const ConvertReport r = convert_acquisition(dir + "/manifest.json", dir + "/taps.nfl", o);
        const LightField lf = LightField::load(dir + "/taps.nfl");
        CHECK(lf.header().provenance.dual_method == "taps");
        CHECK(lf.header().provenance.dual_taps == k);
        const auto w = lf.wall_irradiance(1.2, {0.0, 0.1, 0.2}, {0.0, -0.1});
        double err = 0;
        for (std::size_t i = 0; i < w.size(); ++i)
            err = std::max(err, std::fabs(w[i] - ref[i]) / ref[0]);
        INFO("K = " << k << " error " << err);
        CHECK(err <= prev);
        prev = err;
        // Truncation shows in the round trip while K is below the grid's count (5 on S).
        // (M has 19 functions per axis, so K = 21 is exact everywhere.)
        if (k < 19)
            CHECK(r.roundtrip_residual > 1e-6);
        else
            CHECK(r.roundtrip_residual < 1e-12);
    }
    CHECK(prev < 1e-6);  // K = 21 spans every axis of this small grid: exact
}

TEST_CASE("converter: saturated pixels are counted and reported per image",
          "[converter][bad-data]") {
    const std::string dir = tiny_acquisition("saturated");
    nlohmann::json j = load(dir + "/manifest.json");
    j["units"]["saturation"] = 5.0;
    save(dir + "/manifest.json", j);
    write_float_image(dir + "/img_2_2.exr", 60, 50, 7.0f);  // every pixel of one image at 7 > 5
    const ConvertReport r = convert_acquisition(dir + "/manifest.json", dir + "/out.nfl");
    CHECK(r.saturated_pixels == 3000u);
    bool warned = false;
    for (const auto& w : r.warnings)
        warned |= w.find("3000 saturated pixels (>= 5.000000) in 1 images: img_2_2.exr (3000)") !=
                  std::string::npos;
    CHECK(warned);
    j["units"]["saturation"] = -1;
    save(dir + "/manifest.json", j);
    CHECK_THROWS_WITH(convert_acquisition(dir + "/manifest.json", dir + "/out2.nfl"),
                      Catch::Contains("field 'units.saturation'"));
}

TEST_CASE("converter: negative pixels are kept, counted and located per image",
          "[converter][bad-data]") {
    // Camera noise makes dark pixels negative; a lab wants to continue, and to know where.
    const std::string dir = tiny_acquisition("negative");
    std::vector<float> px(60 * 50, 0.01f);
    px[7 * 60 + 10] = -0.002f;  // (x, y) = (10, 7)
    px[30 * 60 + 40] = -0.001f;
    OIIO::ImageSpec spec(60, 50, 1, OIIO::TypeDesc::FLOAT);
    auto o = OIIO::ImageOutput::create(dir + "/img_1_3.exr");
    REQUIRE(o);
    REQUIRE(o->open(dir + "/img_1_3.exr", spec));
    REQUIRE(o->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    o->close();
    const ConvertReport r = convert_acquisition(dir + "/manifest.json", dir + "/out.nfl");
    CHECK(r.negative_pixels == 2u);
    bool warned = false;
    for (const auto& w : r.warnings)
        warned |= w.find(
                      "2 negative pixels (noise?) in 1 images were kept as measured: img_1_3.exr "
                      "(2, first at (10, 7))") != std::string::npos;
    CHECK(warned);
}

TEST_CASE("converter: images mapped by a 3x3 homography convert like the rectified ones",
          "[converter][homography]") {
    // The tiny acquisition's rectified images, re-photographed by a tilted camera: camera
    // pixel (x + ½, y + ½) sees the screen point H·(x + ½, y + ½, 1) (a mild perspective,
    // 90 x 75 pixels for the 60 x 50 rectified ones). The converter must resample them back.
    const std::string dir = tiny_acquisition("homography");
    const std::array<double, 9> H = {0.0135, 0.0006, -0.62, -0.0004, -0.0135,
                                     0.51,   2e-5,   -1e-5, 1.0};
    const int CW = 90, CHh = 75, W = 60, Hh = 50;
    auto j = load(dir + "/manifest.json");
    for (auto& im : j["images"]) {
        const std::string file = im["file"].get<std::string>();
        auto in = OIIO::ImageInput::open(dir + "/" + file);
        REQUIRE(in);
        std::vector<float> rect(std::size_t(W * Hh));
        REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, rect.data()));
        in->close();
        std::vector<float> cam(std::size_t(CW * CHh), 0.0f);
        for (int y = 0; y < CHh; ++y)
            for (int x = 0; x < CW; ++x) {
                const double X = x + 0.5, Y = y + 0.5, w = H[6] * X + H[7] * Y + H[8];
                const double s = (H[0] * X + H[1] * Y + H[2]) / w,
                             t = (H[3] * X + H[4] * Y + H[5]) / w;
                // Bilinear in the rectified image (pixel centres; screen 1.2 x 1.0 m centred).
                const double fx = (s + 0.6) / 0.02 - 0.5, fy = (0.5 - t) / 0.02 - 0.5;
                const int x0 = int(std::floor(fx)), y0 = int(std::floor(fy));
                if (x0 < 0 || y0 < 0 || x0 + 1 >= W || y0 + 1 >= Hh) continue;
                const double ax = fx - x0, ay = fy - y0;
                auto at = [&](int xx, int yy) { return double(rect[std::size_t(yy * W + xx)]); };
                cam[std::size_t(y * CW + x)] =
                    float((1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
                          ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1)));
            }
        OIIO::ImageSpec spec(CW, CHh, 1, OIIO::TypeDesc::FLOAT);
        auto out = OIIO::ImageOutput::create(dir + "/cam_" + file);
        REQUIRE(out);
        REQUIRE(out->open(dir + "/cam_" + file, spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, cam.data()));
        out->close();
        im["file"] = "cam_" + file;
    }
    j["screen"]["mapping"] = "homography";
    j["screen"]["homography"] = H;
    j["screen"]["camera_pixels"] = {CW, CHh};
    save(dir + "/manifest_cam.json", j);
    convert_acquisition(dir + "/manifest.json", dir + "/rect.nfl");
    const auto rep = convert_acquisition(dir + "/manifest_cam.json", dir + "/cam.nfl");
    CHECK(rep.roundtrip_residual < 1e-12);
    const LightField a = LightField::load(dir + "/rect.nfl"),
                     b = LightField::load(dir + "/cam.nfl");
    // Same wall through both: two bilinear resamplings smooth the images by about a pixel
    // (20 mm here, against a 60 mm M basis), so not round-off: measured 0.47% RMS of the
    // peak (max 1.7%); tolerance 1.5%.
    WallMap wa = make_wall(1.5, 14.0, 21), wb = wa;
    wa.values = a.wall_irradiance(1.5, wa.xs(), wa.ys());
    wb.values = b.wall_irradiance(1.5, wb.xs(), wb.ys());
    const WallError e = compare_walls(wb, wa, 12.0);
    INFO("homography vs rectified: RMS " << 100 * e.rms_rel_peak << "%, max "
                                         << 100 * e.max_rel_peak << "% of the peak");
    CHECK(e.rms_rel_peak < 0.015);
    CHECK(b.flux() == Approx(a.flux()).epsilon(0.02));
    // A singular homography is refused with the field named.
    j["screen"]["homography"] = {1, 2, 3, 2, 4, 6, 0, 0, 1};
    save(dir + "/manifest_bad.json", j);
    CHECK_THROWS_WITH(convert_acquisition(dir + "/manifest_bad.json", dir + "/bad.nfl"),
                      Catch::Contains("screen.homography") && Catch::Contains("invertible"));
}

TEST_CASE(
    "converter: a manifest that would allocate without bound or render NaN is refused before any "
    "image is read",
    "[converter][bad-data][hard]") {
    // Each once passed: screen_z_m 1e308 (NaN walls), 10^8 screen pixels (7.7 GB of pixel
    // integrals for a 30 KB manifest), a 1 nm reconstruction spacing (a tensor of 10^18).
    const std::string dir = tiny_acquisition("limits");
    const nlohmann::json good = load(dir + "/manifest.json");
    auto with = [&](const std::function<void(nlohmann::json&)>& edit, const std::string& message) {
        nlohmann::json j = good;
        edit(j);
        save(dir + "/manifest.json", j);
        expect_failure(dir, message);
    };
    with([](nlohmann::json& j) { j["geometry"]["screen_z_m"] = 1e308; },
         "field 'geometry.screen_z_m'");
    with(
        [](nlohmann::json& j) {
            j["screen"]["pixels"] = {100000000, 4};
        },
        "field 'screen.pixels[0]'");
    with(
        [](nlohmann::json& j) {
            j["reconstruction"]["spacing_m"] = {1e-9, 1e-9};
        },
        "at most 2^31 coefficients");
    with(
        [](nlohmann::json& j) {
            j["filter"]["spacing_m"] = {1e-12, 0.05};
        },
        "field 'filter.spacing_m[0]'");
    save(dir + "/manifest.json", good);
    CHECK_NOTHROW(convert_acquisition(dir + "/manifest.json", dir + "/out.nfl"));
}

TEST_CASE(
    "converter: a manifest nested 10^5 deep, a device or a FIFO as an image are refused, never a "
    "hang or a crash",
    "[converter][bad-data][hard]") {
    const std::string dir = tiny_acquisition("hostile-paths");
    const nlohmann::json good = load(dir + "/manifest.json");
    // 10^5 nested arrays (10^6 overflowed the stack in the parser's recursion): refused
    // from the text before parsing, naming the depth.
    {
        std::string text = good.dump();
        text.pop_back();
        text += ",\"luminaire\":" + std::string(100000, '[') + std::string(100000, ']') + "}";
        std::ofstream(dir + "/manifest.json") << text;
        expect_failure(dir, "JSON nested at most 64 levels deep");
    }
    // /dev/zero and a FIFO as the first image: OpenImageIO would read forever or block.
    nlohmann::json j = good;
    j["images"][0]["file"] = "/dev/zero";
    save(dir + "/manifest.json", j);
    expect_failure(dir, "not a regular file");
    const std::string fifo = dir + "/fifo.exr";
    std::remove(fifo.c_str());
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    j["images"][0]["file"] = "fifo.exr";
    save(dir + "/manifest.json", j);
    expect_failure(dir, "not a regular file");
    // The manifest itself as a FIFO.
    const std::string mfifo = dir + "/manifest-fifo.json";
    std::remove(mfifo.c_str());
    REQUIRE(::mkfifo(mfifo.c_str(), 0600) == 0);
    CHECK_THROWS_WITH(convert_acquisition(mfifo, dir + "/out.nfl"),
                      Catch::Contains("not a regular file"));
    save(dir + "/manifest.json", good);
}

namespace {

// Every image of an acquisition rewritten by OpenImageIO as `ext` (its pixels, `channels`
// copies of the first: "Y" for 1, "R", "G", "B"[, "A" = 1] otherwise) and the manifest
// pointed at the new files.
void rewrite_images(const std::string& dir, const std::string& ext, int channels) {
    nlohmann::json j = load(dir + "/manifest.json");
    for (auto& im : j["images"]) {
        const std::string from = dir + "/" + im["file"].get<std::string>();
        auto in = OIIO::ImageInput::open(from);
        REQUIRE(in);
        const int w = in->spec().width, h = in->spec().height;
        std::vector<float> y(std::size_t(w) * std::size_t(h));
        REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, y.data()));
        in->close();
        std::vector<float> px(y.size() * std::size_t(channels));
        for (std::size_t i = 0; i < y.size(); ++i)
            for (int c = 0; c < channels; ++c)
                px[i * std::size_t(channels) + std::size_t(c)] = c == 3 ? 1.0f : y[i];
        const std::string name = im["file"].get<std::string>() + "." + ext;
        OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::FLOAT);
        if (channels == 1) spec.channelnames = {"Y"};
        auto out = OIIO::ImageOutput::create(dir + "/" + name);
        REQUIRE(out);
        REQUIRE(out->open(dir + "/" + name, spec));
        REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
        out->close();
        im["file"] = name;
    }
    save(dir + "/manifest.json", j);
}

}  // namespace

TEST_CASE("converter: OpenEXR's reader and OpenImageIO's give the same coefficients",
          "[converter][images]") {
    // OpenEXR images are decoded through OpenEXR's own API (issue 32: OpenImageIO's layer
    // cost a quarter of a conversion), other formats through OpenImageIO: the same pixels
    // give bit-identical coefficients either way, for Y, RGB and RGBA images.
    const std::string dir = tiny_acquisition("readers");
    const ConvertReport ref = convert_acquisition(dir + "/manifest.json", dir + "/exr.nfl");
    const NflCoefficients c0 = read_nfl(dir + "/exr.nfl").coefficients;
    REQUIRE(c0.channels == 1);
    const nlohmann::json good = load(dir + "/manifest.json");
    for (const auto& [ext, channels] :
         std::vector<std::pair<std::string, int>>{{"tif", 1}, {"exr", 3}, {"tif", 3}, {"exr", 4}}) {
        save(dir + "/manifest.json", good);
        rewrite_images(dir, ext, channels);
        INFO(ext << " with " << channels << " channels");
        const ConvertReport r = convert_acquisition(dir + "/manifest.json", dir + "/other.nfl");
        const NflCoefficients c = read_nfl(dir + "/other.nfl").coefficients;
        const std::size_t nc = channels == 1 ? 1 : 3;
        REQUIRE(c.channels == std::int64_t(nc));
        REQUIRE(c.data.size() == nc * c0.data.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < c0.data.size(); ++i)
            for (std::size_t k = 0; k < nc; ++k) differ += c.data[i * nc + k] != c0.data[i];
        CHECK(differ == 0);
        CHECK(r.flux == ref.flux);
    }
    save(dir + "/manifest.json", good);
}

TEST_CASE("converter: a truncated or corrupt OpenEXR image is named, nothing is written",
          "[converter][bad-data]") {
    const std::string dir = tiny_acquisition("corrupt-exr");
    const std::string path = dir + "/img_1_2.exr";
    std::string bytes;
    {
        std::ifstream f(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(f), {});
    }
    REQUIRE(bytes.size() > 1000);
    // Half the file: the line-offset table is whole, the pixel blocks are not.
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() / 2);
    expect_failure(dir, "img_1_2.exr");
    expect_failure(dir, "cannot decode image");
    // The pixel blocks overwritten with garbage: zlib refuses them.
    std::string garbage = bytes;
    for (std::size_t i = garbage.size() / 2; i < garbage.size(); ++i) garbage[i] = char(i * 7919);
    std::ofstream(path, std::ios::binary | std::ios::trunc) << garbage;
    expect_failure(dir, "img_1_2.exr");
}

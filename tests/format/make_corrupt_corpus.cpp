// Writes the named corrupt .nfl files of tests/data/corrupt/ (regenerate with
// scripts/make-corrupt-corpus). Each starts from a valid file and breaks one thing; the
// message each must produce is asserted in test_corrupt_corpus.cpp.
#include <Imath/half.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfDoubleAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfVecAttribute.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "nearfield/format/checksum.h"
#include "nearfield/format/nfl_io.h"
#include "nfl_samples.h"

using namespace nearfield;
namespace nt = nearfield_test;

namespace {

std::string dir;

std::vector<char> load(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
}
void save(const std::string& name, const std::vector<char>& b) {
    std::ofstream f(dir + "/" + name, std::ios::binary);
    f.write(b.data(), std::streamsize(b.size()));
}

// Rewrite a valid file through OpenEXR with its header and/or pixels edited.
void rewrite(const std::string& src, const std::string& name,
             const std::function<void(Imf::Header&)>& edit,
             const std::function<void(std::vector<float>&, Imf::Header&)>& edit_pixels = {}) {
    Imf::InputFile in(src.c_str());
    Imf::Header h = in.header();
    const Imath::Box2i dw = h.dataWindow();
    const int w = dw.max.x + 1, ht = dw.max.y + 1;
    std::vector<std::string> chans;
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) chans.push_back(it.name());
    std::vector<float> px(std::size_t(w) * ht * chans.size());
    Imf::FrameBuffer fb;
    const std::size_t xs = 4 * chans.size(), ys = xs * std::size_t(w);
    for (std::size_t c = 0; c < chans.size(); ++c)
        fb.insert(chans[c], Imf::Slice(Imf::FLOAT, (char*)(px.data() + c), xs, ys));
    in.setFrameBuffer(fb);
    in.readPixels(0, ht - 1);
    edit(h);
    if (edit_pixels) edit_pixels(px, h);
    const Imath::Box2i ndw = h.dataWindow();
    std::vector<float> out_px = px;
    out_px.resize(std::size_t(ndw.max.x + 1) * std::size_t(ndw.max.y + 1) * chans.size(), 0.0f);
    Imf::OutputFile out((dir + "/" + name).c_str(), h);
    Imf::FrameBuffer ofb;
    const std::size_t oys = xs * std::size_t(ndw.max.x + 1);
    std::vector<std::vector<half>> halves(chans.size());
    for (std::size_t c = 0; c < chans.size(); ++c) {
        const Imf::Channel* ch = h.channels().findChannel(chans[c]);
        if (!ch) continue;
        if (ch->type == Imf::HALF) {  // OpenEXR wants a half slice for a half channel
            auto& hv = halves[c];
            for (std::size_t i = c; i < out_px.size(); i += chans.size())
                hv.push_back(half(out_px[i]));
            ofb.insert(chans[c],
                       Imf::Slice(Imf::HALF, (char*)hv.data(), 2, 2 * std::size_t(ndw.max.x + 1)));
        } else {
            ofb.insert(chans[c], Imf::Slice(Imf::FLOAT, (char*)(out_px.data() + c), xs, oys));
        }
    }
    out.setFrameBuffer(ofb);
    out.writePixels(ndw.max.y + 1);
}

// Offset of the 4-byte size field of attribute `name` of type `type` in a file's bytes.
std::size_t size_field(const std::vector<char>& b, const std::string& name,
                       const std::string& type) {
    std::string key = name;
    key += '\0';
    key += type;
    key += '\0';
    const auto it = std::search(b.begin(), b.end(), key.begin(), key.end());
    if (it == b.end()) throw std::runtime_error("attribute not found: " + name);
    return std::size_t(it - b.begin()) + key.size();
}
void put_u32(std::vector<char>& b, std::size_t at, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) b[at + std::size_t(i)] = char((v >> (8 * i)) & 0xFF);
}
std::uint32_t get_u32(const std::vector<char>& b, std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(std::uint8_t(b[at + std::size_t(i)])) << (8 * i);
    return v;
}

void set_string(Imf::Header& h, const char* n, const std::string& v) {
    h.insert(n, Imf::StringAttribute(v));
}
void set_double(Imf::Header& h, const char* n, double v) { h.insert(n, Imf::DoubleAttribute(v)); }

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_corrupt_corpus DIR\n");
        return 2;
    }
    dir = argv[1];
    const std::string good = dir + "/.good.nfl", raw = dir + "/.good_raw.nfl",
                      cyl = dir + "/.good_cyl.nfl", rgb = dir + "/.good_rgb.nfl",
                      spec = dir + "/.good_spectral.nfl";
    NflHeader h = nt::planar_header();
    write_nfl(good, h, nt::coefficients_for(h));
    NflHeader hr = h;
    hr.compression = Compression::None;
    write_nfl(raw, hr, nt::coefficients_for(hr));
    NflHeader hc = nt::cylindrical_header();
    write_nfl(cyl, hc, nt::coefficients_for(hc));
    NflHeader hrgb = h;
    hrgb.channels = {"R", "G", "B"};
    write_nfl(rgb, hrgb, nt::coefficients_for(hrgb));
    NflHeader hs = h;
    hs.channels = {"S000", "S001", "S002", "S003"};
    hs.wavelengths_nm = {450, 550, 650, 750};
    write_nfl(spec, hs, nt::coefficients_for(hs));

    const std::vector<char> g = load(good), r = load(raw);
    // Byte-level damage.
    save("empty.nfl", {});
    const std::string text = "this is a text file, not a light field\n";
    save("text_file.nfl", {text.begin(), text.end()});
    save("png_signature.nfl", {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n', 0, 0, 0, 13});
    save("truncated_at_4.nfl", {g.begin(), g.begin() + 4});
    save("truncated_at_40.nfl", {g.begin(), g.begin() + 40});
    save("truncated_mid_header.nfl", {g.begin(), g.begin() + 400});
    save("truncated_in_pixels.nfl", {g.begin(), g.end() - 40});
    save("truncated_last_byte.nfl", {g.begin(), g.end() - 1});
    {
        auto b = r;
        b[b.size() - 3] ^= 0x04;  // a mantissa bit of the last coefficient
        save("bitflip_last_coefficient.nfl", b);
        auto c = r;
        c[c.size() - 4 * std::size_t(h.mosaic_width()) * std::size_t(h.mosaic_height()) + 1] ^=
            0x10;
        save("bitflip_first_coefficient.nfl", c);
    }
    {
        auto b = g;
        b[4] = 3;
        save("exr_version_3.nfl", b);
        auto t = g;
        t[5] |= 0x02;  // bit 9: tiled
        save("tiled_flag.nfl", t);
    }
    // Header-structure damage found by the fuzzer (each once made OpenEXR allocate
    // gigabytes before failing): sizes that disagree with the attribute's content.
    {
        auto b = g;
        const std::size_t at = size_field(b, "channels", "chlist");
        put_u32(b, at, get_u32(b, at) + 19);
        save("fuzz_chlist_size_overrun.nfl", b);
        auto d = g;
        put_u32(d, size_field(d, "dataWindow", "box2i"), 0);
        save("fuzz_box2i_size_zero.nfl", d);
        auto e = g;
        put_u32(e, size_field(e, "nearfield.provenance.software", "string"), 0x7fff0000u);
        save("fuzz_attribute_size_past_eof.nfl", e);
        auto f = g;
        const std::size_t v = size_field(f, "nearfield.version", "int");
        f[v - 2] = 'x';  // type "int" becomes "inx": an opaque type of declared size
        save("fuzz_opaque_attribute_type.nfl", f);
    }
    // Attribute-level damage.
    rewrite(good, "missing_version.nfl", [](Imf::Header& x) { x.erase("nearfield.version"); });
    rewrite(good, "version_2.nfl",
            [](Imf::Header& x) { x.insert("nearfield.version", Imf::IntAttribute(2)); });
    rewrite(good, "version_as_string.nfl", [](Imf::Header& x) {
        x.erase("nearfield.version");
        set_string(x, "nearfield.version", "1");
    });
    rewrite(good, "missing_configuration.nfl",
            [](Imf::Header& x) { x.erase("nearfield.configuration"); });
    rewrite(good, "configuration_spherical.nfl",
            [](Imf::Header& x) { set_string(x, "nearfield.configuration", "spherical"); });
    rewrite(good, "extra_attribute.nfl",
            [](Imf::Header& x) { set_string(x, "nearfield.colour", "blue"); });
    rewrite(good, "missing_basis_m_degree.nfl",
            [](Imf::Header& x) { x.erase("nearfield.basis_m.degree"); });
    rewrite(good, "degree_12.nfl",
            [](Imf::Header& x) { x.insert("nearfield.basis_s.degree", Imf::IntAttribute(12)); });
    rewrite(good, "spacing_zero.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_s.spacing_m", Imf::V2dAttribute({0.0, 0.0455}));
    });
    rewrite(good, "spacing_negative.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_m.spacing_m", Imf::V2dAttribute({0.01638, -0.01638}));
    });
    rewrite(good, "spacing_nan.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_m.spacing_m", Imf::V2dAttribute({NAN, 0.01638}));
    });
    rewrite(good, "origin_inf.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_s.origin_m", Imf::V2dAttribute({INFINITY, 0.0}));
    });
    rewrite(good, "plane_m_before_s.nfl",
            [](Imf::Header& x) { set_double(x, "nearfield.planar.m_z_m", 0.2); });
    rewrite(good, "plane_z_nan.nfl",
            [](Imf::Header& x) { set_double(x, "nearfield.planar.s_z_m", NAN); });
    rewrite(cyl, "cylinder_radius_zero.nfl",
            [](Imf::Header& x) { set_double(x, "nearfield.cylinder.radius_s_m", 0.0); });
    rewrite(cyl, "cylinder_radii_swapped.nfl", [](Imf::Header& x) {
        set_double(x, "nearfield.cylinder.radius_s_m", 1.0);
        set_double(x, "nearfield.cylinder.radius_m_m", 0.7);
    });
    rewrite(good, "count_zero.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_m.count", Imf::V2iAttribute({0, 3}));
    });
    rewrite(good, "count_overflow_64bit.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_s.count", Imf::V2iAttribute({1 << 24, 1 << 24}));
        x.insert("nearfield.basis_m.count", Imf::V2iAttribute({1 << 24, 1 << 24}));
    });
    rewrite(good, "count_over_limit.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_s.count", Imf::V2iAttribute({1000, 1000}));
        x.insert("nearfield.basis_m.count", Imf::V2iAttribute({1000, 1000}));
    });
    rewrite(good, "mosaic_size_mismatch.nfl", [](Imf::Header& x) {
        x.insert("nearfield.basis_m.count", Imf::V2iAttribute({5, 3}));
    });
    rewrite(good, "channels_declared_rgb_stored_y.nfl", [](Imf::Header& x) {
        set_string(x, "nearfield.channels", "R,G,B");
        x.erase("nearfield.flux.Y");
        for (const char* c : {"nearfield.flux.R", "nearfield.flux.G", "nearfield.flux.B"})
            set_double(x, c, 0.0);
    });
    rewrite(rgb, "channels_mixed_types.nfl",
            [](Imf::Header& x) { x.channels()["G"].type = Imf::HALF; });
    rewrite(good, "units_candela.nfl",
            [](Imf::Header& x) { set_string(x, "nearfield.units", "candela"); });
    rewrite(good, "flux_missing.nfl", [](Imf::Header& x) { x.erase("nearfield.flux.Y"); });
    rewrite(good, "flux_nan.nfl", [](Imf::Header& x) { set_double(x, "nearfield.flux.Y", NAN); });
    rewrite(good, "flux_inconsistent.nfl", [](Imf::Header& x) {
        auto& a = x.template typedAttribute<Imf::DoubleAttribute>("nearfield.flux.Y").value();
        a = a * 1.01 + 1.0;
    });
    // A NaN whose checksum matches, so only the value pass can catch it.
    rewrite(
        good, "nan_coefficient.nfl", [](Imf::Header&) {},
        [](std::vector<float>& px, Imf::Header& x) {
            px[5] = NAN;
            char cs[24];
            std::snprintf(cs, sizeof cs, "crc32c:%08x", crc32c(0, px.data(), px.size() * 4));
            set_string(x, "nearfield.checksum", cs);
        });
    rewrite(spec, "spectral_without_wavelengths.nfl",
            [](Imf::Header& x) { x.erase("nearfield.channels.wavelengths_nm"); });
    rewrite(good, "checksum_malformed.nfl",
            [](Imf::Header& x) { set_string(x, "nearfield.checksum", "md5:0123"); });
    rewrite(good, "checksum_wrong.nfl",
            [](Imf::Header& x) { set_string(x, "nearfield.checksum", "crc32c:00000000"); });
    rewrite(good, "lossy_compression.nfl",
            [](Imf::Header& x) { x.compression() = Imf::PXR24_COMPRESSION; });
    rewrite(good, "scale_zero.nfl", [](Imf::Header& x) { set_double(x, "nearfield.scale", 0.0); });
    rewrite(good, "dual_method_unknown.nfl",
            [](Imf::Header& x) { set_string(x, "nearfield.provenance.dual_method", "magic"); });
    rewrite(good, "data_window_offset.nfl", [](Imf::Header& x) {
        x.dataWindow() = Imath::Box2i({1, 0}, {12, 5});
        x.displayWindow() = x.dataWindow();
    });
    {
        // A large declared mosaic (2048 x 2048 floats, 16 MiB) cut to 4 KiB.
        NflHeader big = nt::planar_header(64, 64, 32, 32);
        NflCoefficients c;
        c.width = big.mosaic_width();
        c.height = big.mosaic_height();
        c.channels = 1;
        c.data.assign(std::size_t(c.width * c.height), 0.0f);
        const std::string p = dir + "/.big.nfl";
        write_nfl(p, big, c);
        auto b = load(p);
        b.resize(4096);
        save("file_too_small_for_mosaic.nfl", b);
        std::remove(p.c_str());
    }
    for (const auto& p : {good, raw, cyl, rgb, spec}) std::remove(p.c_str());
    std::printf("corrupt corpus written to %s\n", dir.c_str());
    return 0;
}

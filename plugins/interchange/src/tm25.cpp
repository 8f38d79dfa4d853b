#include "nearfield/interchange/tm25.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "nearfield/emission.h"
#include "nearfield/error.h"
#include "nearfield/input_file.h"
#include "nearfield/output_file.h"
#include "nearfield/progress.h"
#include "nearfield/rng.h"
#include "nearfield/size_limit.h"
#include "nearfield/text_file.h"
#include "nearfield/utc_time.h"

namespace nearfield {

namespace {

constexpr std::size_t kFixedHeader = 256, kFlags = 32, kDescriptions = 9 * 1000 * 4,
                      kColumnName = 512;

template <typename T>
T get(const std::vector<char>& b, std::size_t at) {
    T v;
    std::memcpy(&v, b.data() + at, sizeof v);
    return v;
}

// A UTF-32 field of n characters, kept as UTF-8 for ASCII and '?' for the rest.
std::string utf32(const std::vector<char>& b, std::size_t at, std::size_t n) {
    std::string s;
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t c = get<std::uint32_t>(b, at + 4 * i);
        if (c == 0) break;
        s += c < 128 ? char(c) : '?';
    }
    return s;
}

}  // namespace

double Tm25RaySet::flux(std::size_t i) const {
    const int col = has_radiant ? radiant_item : luminous_item;
    return col >= 0 ? double(ray(i)[col]) : 0.0;
}

Tm25RaySet read_tm25(const std::string& path) {
    // Any size (ray files of 10^8 rays are real): the rays are counted against it below.
    input_file_size(path, "TM-25 file", UINT64_MAX);
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open TM-25 file", path);
    std::vector<char> head(kFixedHeader + kFlags + kDescriptions);
    in.read(head.data(), std::streamsize(head.size()));
    if (in.gcount() < std::streamsize(kFixedHeader))
        throw Error("file shorter than a TM-25 header", path, "4.7.1", "at least 256 bytes",
                    std::to_string(in.gcount()) + " bytes");
    if (std::memcmp(head.data(), "TM25", 4) != 0)
        throw Error("not a TM-25 ray file", path, "4.7.1.1 file type", "'TM25'",
                    "'" + std::string(head.data(), 4) + "'");
    if (in.gcount() < std::streamsize(head.size()))
        throw Error("file ends inside the header", path, "4.7.3 descriptions",
                    std::to_string(head.size()) + " bytes", std::to_string(in.gcount()) + " bytes");
    Tm25RaySet r;
    const std::int32_t version = get<std::int32_t>(head, 4);
    if (version != 2013)
        throw Error("unsupported TM-25 version", path, "4.7.1.2 file version", "2013",
                    std::to_string(version));
    r.creation_method = get<std::int32_t>(head, 8);
    r.luminous_flux = get<float>(head, 12);
    r.radiant_flux = get<float>(head, 16);
    r.n_rays = get<std::uint64_t>(head, 20);
    r.date = std::string(head.data() + 28, strnlen(head.data() + 28, 28));
    r.spectrum_type = get<std::int32_t>(head, 60);
    r.wavelength_nm = get<float>(head, 64);
    const std::int32_t n_spectra = get<std::int32_t>(head, 76);
    r.additional_items = get<std::int32_t>(head, 80);
    const std::int32_t text_bytes = get<std::int32_t>(head, 84);
    if (n_spectra < 0 || n_spectra > 100000)
        throw Error("bad number of spectral tables", path, "4.7.1.13", "0…100000",
                    std::to_string(n_spectra));
    if (r.additional_items < 0 || r.additional_items > 1000)
        throw Error("bad number of additional ray items", path, "4.7.1.14", "0…1000",
                    std::to_string(r.additional_items));
    if (text_bytes < 0 || text_bytes % 32 != 0)
        throw Error("bad additional text block size", path, "4.7.1.15", "a multiple of 32 >= 0",
                    std::to_string(text_bytes));
    std::int32_t flag[8];
    for (int i = 0; i < 8; ++i)
        flag[i] = get<std::int32_t>(head, kFixedHeader + 4 * std::size_t(i));
    if (flag[0] != 1 || flag[1] != 1)
        throw Error("position and direction flags must be 1", path, "4.7.2.1/4.7.2.2", "1 and 1",
                    std::to_string(flag[0]) + " and " + std::to_string(flag[1]));
    for (int i = 2; i < 8; ++i)
        if (flag[i] != 0 && flag[i] != 1)
            throw Error("a data flag is neither 0 nor 1", path, "4.7.2." + std::to_string(i + 1),
                        "0 or 1", std::to_string(flag[i]));
    r.has_radiant = flag[2], r.has_wavelength = flag[3], r.has_luminous = flag[4],
    r.has_stokes = flag[5], r.has_tristimulus = flag[6], r.has_spectrum_index = flag[7];
    if (!r.has_radiant && !r.has_luminous)
        throw Error("the rays carry no flux", path, "4.7.2.3/4.7.2.5",
                    "a radiant or luminous flux column", "neither");
    const std::size_t desc = kFixedHeader + kFlags;
    r.name = utf32(head, desc, 1000);
    r.manufacturer = utf32(head, desc + 4000, 1000);
    // Columns: x y z kx ky kz, then radiant flux, wavelength, luminous flux, Stokes ×3,
    // tristimulus X and Z, spectrum index, additional items (TM-25-13 §4.7.7).
    int col = 6;
    if (r.has_radiant) r.radiant_item = col++;
    if (r.has_wavelength) ++col;
    if (r.has_luminous) r.luminous_item = col++;
    if (r.has_stokes) col += 3;
    if (r.has_tristimulus) col += 2;
    if (r.has_spectrum_index) ++col;
    col += r.additional_items;
    r.items = col;
    // Spectral tables (int count, then pairs of floats), zero-padded to 32 bytes.
    std::uint64_t offset = head.size(), spectral = 0;
    for (std::int32_t t = 0; t < n_spectra; ++t) {
        in.seekg(std::streamoff(offset + spectral));
        std::int32_t np = 0;
        in.read(reinterpret_cast<char*>(&np), 4);
        if (!in || np <= 0 || np > 1000000)
            throw Error("bad spectral table", path, "4.7.4 table " + std::to_string(t + 1),
                        "a pair count > 0", std::to_string(np));
        spectral += 4 + 8 * std::uint64_t(np);
    }
    if (spectral % 32) spectral += 32 - spectral % 32;
    offset +=
        spectral + kColumnName * std::uint64_t(r.additional_items) + std::uint64_t(text_bytes);
    r.data_offset = offset;
    in.seekg(0, std::ios::end);
    const std::uint64_t size = std::uint64_t(in.tellg());
    // By division, not n_rays·items·4: a declared count near 2^62 wrapped that product
    // into a small number and passed the check (then the read ran past a 20-byte buffer).
    const std::uint64_t row = std::uint64_t(r.items) * 4;
    if (r.n_rays == 0)
        throw Error("the file declares no rays", path, "4.7.1.6 number of rays", "at least 1", "0");
    if (offset > size || r.n_rays > (size - offset) / row)
        throw Error("the ray data is shorter than the header says", path, "4.7.1.6 number of rays",
                    std::to_string(r.n_rays) + " rays of " + std::to_string(r.items) +
                        " floats after byte " + std::to_string(offset),
                    std::to_string(size) + " bytes in the file");
    r.rays.resize(std::size_t(r.n_rays) * std::size_t(r.items));
    in.seekg(std::streamoff(offset));
    in.read(reinterpret_cast<char*>(r.rays.data()), std::streamsize(r.rays.size() * 4));
    if (!in) throw Error("cannot read the rays", path, "ray data");
    // Positions and directions must be finite; flux finite and not negative.
    for (std::size_t i = 0; i < r.n_rays; ++i) {
        const float* v = r.ray(i);
        for (int k = 0; k < 6; ++k)
            if (!std::isfinite(v[k]))
                throw Error("a ray has a non-finite position or direction", path,
                            "ray " + std::to_string(i), "finite values", std::to_string(v[k]));
        const double f = r.flux(i);
        if (!std::isfinite(f) || f < 0)
            throw Error("a ray has a negative or non-finite flux", path, "ray " + std::to_string(i),
                        ">= 0", std::to_string(f));
    }
    // The header's total (4.7.1.4/4.7.1.5) against the rays. Real writers get it wrong
    // (TM25RaySetTools' own Cyl10k file: 1 lm over 10,000 rays of 1 lm), so the rays are
    // what counts and a disagreement beyond 1% (float32 sums, rounded totals) is reported,
    // naming both: a file whose rays sum to 31,350 W under a header of 1 W no longer passes
    // silently. 0 or NaN: not stated.
    double sum = 0;
    for (std::size_t i = 0; i < r.n_rays; ++i) sum += r.flux(i);
    r.rays_flux = sum;
    const double stated = r.has_radiant ? double(r.radiant_flux) : double(r.luminous_flux);
    if (stated > 0 && std::isfinite(stated) && std::fabs(sum - stated) > 0.01 * stated) {
        char w[320];
        std::snprintf(w, sizeof w,
                      "%s: the header's %s (%s) is %.6g %s but the %llu rays sum to %.6g %s; the "
                      "rays' sum is used",
                      path.c_str(), r.has_radiant ? "radiant flux" : "luminous flux",
                      r.has_radiant ? "4.7.1.5" : "4.7.1.4", stated, r.has_radiant ? "W" : "lm",
                      (unsigned long long)r.n_rays, sum, r.has_radiant ? "W" : "lm");
        r.warnings.push_back(w);
    }
    return r;
}

Tm25RaySet export_tm25(const LightField& lf, const std::string& path, std::uint64_t n,
                       std::uint64_t seed, const std::string& name, bool allow_signed) {
    OutputPlan().output(path, "the ray file").check();  // before any work
    check_header_text("name", name);
    if (n == 0) throw InvalidArgument("rays", ">= 1", "0");
    check_array_size("rays", n, 7 * sizeof(float), "rays of 7 floats");  // before the sampler
    if (!lf.nonnegative() && !allow_signed) {
        char why[160];
        std::snprintf(why, sizeof why, "min coefficient %.4g, sum|c|/sum c = %.3f",
                      lf.min_coefficient(), lf.abs_flux_ratio());
        throw Error(
            "a signed light field is not a ray file: its positive rays would carry more flux than "
            "the file; convert with "
            "--nonnegative (or allow the clamped rays explicitly)",
            path, "coefficients", ">= 0", why);
    }
    const PositiveSampler ps(lf);
    Tm25RaySet r;
    const bool photometric = lf.header().units == Units::Photometric;
    r.has_radiant = !photometric;
    r.has_luminous = photometric;
    r.items = 7;
    (photometric ? r.luminous_item : r.radiant_item) = 6;
    r.n_rays = n;
    r.name = name;
    r.manufacturer = "nearfield";
    r.rays.resize(std::size_t(n) * 7);
    Rng rng(seed);
    // Reported (and cancellable, cancel.h) every 2^16 rays: 10^9 rays take minutes.
    constexpr std::uint64_t kBatch = 1 << 16;
    Progress progress("export TM-25", n, "rays");
    for (std::uint64_t i = 0; i < n; ++i) {
        if ((i + 1) % kBatch == 0 || i + 1 == n) progress.add((i % kBatch) + 1);
        Photon ph;
        while (!ps.sample(rng, ph)) {
        }
        float* v = r.rays.data() + std::size_t(i) * 7;
        const Vec3 d = normalize(ph.direction);
        v[0] = float(ph.origin.x * 1000), v[1] = float(ph.origin.y * 1000),
        v[2] = float(ph.origin.z * 1000);  // mm
        v[3] = float(d.x), v[4] = float(d.y), v[5] = float(d.z);
    }
    progress.finish();
    // Each ray carries the positive flux / n; the positive flux is estimated by the
    // rejection itself (|L| flux × acceptance rate), known only once the rays are drawn.
    const double per_ray = ps.positive_flux() / double(n);
    for (std::uint64_t i = 0; i < n; ++i) r.rays[std::size_t(i) * 7 + 6] = float(per_ray);
    const float total = float(ps.positive_flux()),
                none = std::numeric_limits<float>::signaling_NaN();
    r.radiant_flux = photometric ? none : total;
    r.luminous_flux = photometric ? total : none;
    r.date = utc_now("%Y-%m-%dT%H:%M:%SZ");
    write_text_file(path, [&](std::ostream& o) {
        std::vector<char> h(kFixedHeader + kFlags + kDescriptions, 0);
        auto put = [&](std::size_t at, const void* v, std::size_t bytes) {
            std::memcpy(h.data() + at, v, bytes);
        };
        const std::int32_t version = 2013, method = 0;
        put(0, "TM25", 4);
        put(4, &version, 4);
        put(8, &method, 4);
        put(12, &r.luminous_flux, 4);
        put(16, &r.radiant_flux, 4);
        put(20, &r.n_rays, 8);
        put(28, r.date.data(), std::min<std::size_t>(28, r.date.size()));
        const std::int32_t flags[8] = {1, 1, r.has_radiant ? 1 : 0, 0, r.has_luminous ? 1 : 0, 0,
                                       0, 0};
        put(kFixedHeader, flags, sizeof flags);
        auto text = [&](std::size_t field, const std::string& s) {
            for (std::size_t i = 0; i < s.size() && i < 999; ++i) {
                const std::uint32_t c = std::uint8_t(s[i]);
                put(kFixedHeader + kFlags + field * 4000 + 4 * i, &c, 4);
            }
        };
        text(0, r.name);
        text(1, r.manufacturer);
        text(3, lf.nonnegative() ? "nearfield export_tm25 (non-negative light field, exact flux)"
                                 : "nearfield export_tm25 (positive part max(L,0) of a signed "
                                   "light field: more flux than the file)");
        text(4, "nearfield");
        text(7, "rays start on the light field's S surface; equal flux per ray");
        o.write(h.data(), std::streamsize(h.size()));
        o.write(reinterpret_cast<const char*>(r.rays.data()), std::streamsize(r.rays.size() * 4));
    });
    r.data_offset = kFixedHeader + kFlags + kDescriptions;
    return r;
}

std::vector<FluxRay> flux_rays(const Tm25RaySet& rays) {
    std::vector<FluxRay> out(std::size_t(rays.n_rays));
    for (std::size_t i = 0; i < out.size(); ++i) {
        const float* v = rays.ray(i);
        out[i] = {{1e-3 * v[0], 1e-3 * v[1], 1e-3 * v[2]}, {v[3], v[4], v[5]}, rays.flux(i)};
    }
    return out;
}

RayProjectionReport import_tm25(const std::string& path, const std::string& out_nfl,
                                RayProjectionSettings settings) {
    // Before any work: the light field may not replace the ray file it is made from.
    OutputPlan().input(path, "the ray file").output(out_nfl, "the light field").check();
    const Tm25RaySet set = read_tm25(path);
    settings.photometric = set.photometric();
    RayProjectionReport r = project_rays(flux_rays(set), out_nfl, settings, path);
    r.warnings = set.warnings;
    return r;
}

}  // namespace nearfield

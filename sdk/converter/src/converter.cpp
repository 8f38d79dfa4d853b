#include "nearfield/converter.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <mutex>
#include <new>

#include "nearfield/bspline.h"
#include "nearfield/cancel.h"
#include "nearfield/dual.h"
#include "nearfield/error.h"
#include "nearfield/format/mosaic.h"
#include "nearfield/format/nfl_io.h"
#include "nearfield/gram.h"
#include "nearfield/input_file.h"
#include "nearfield/output_file.h"
#include "nearfield/parallel.h"
#include "nearfield/progress.h"

namespace nearfield {

namespace {

// Exact integrals of the basis over each pixel interval [edge_i, edge_(i+1)] of one axis:
// first index and up to p+2 values per pixel.
struct PixelIntegrals {
    std::vector<std::ptrdiff_t> first;
    std::vector<double> values;  // (p+2) per pixel
    int width = 0;
};

PixelIntegrals pixel_integrals(const UniformBSpline& b, double lo, double pixel, int n,
                               bool reversed) {
    PixelIntegrals r;
    r.width = b.degree() + 2;
    r.first.resize(std::size_t(n));
    r.values.assign(std::size_t(n) * std::size_t(r.width), 0.0);
    for (int i = 0; i < n; ++i) {
        // reversed: image rows run top (t max) to bottom.
        const double a = reversed ? lo - (i + 1) * pixel : lo + i * pixel, c = a + pixel;
        const double z = (a - b.origin()) / b.spacing() - 0.5 * (b.degree() + 1);
        const std::ptrdiff_t k0 = std::ptrdiff_t(std::floor(z));
        r.first[std::size_t(i)] = k0 + 1;
        for (int q = 0; q < r.width; ++q) {
            const std::ptrdiff_t k = k0 + 1 + q;
            if (k >= 0 && k < std::ptrdiff_t(b.count()))
                r.values[std::size_t(i) * std::size_t(r.width) + std::size_t(q)] =
                    b.integral(k, a, c);
        }
    }
    return r;
}

std::string image_path(const Manifest& m, const std::string& file) {
    return (!file.empty() && file[0] == '/') ? file : m.directory + "/" + file;
}

}  // namespace

std::vector<std::string> manifest_image_paths(const Manifest& m) {
    std::vector<std::string> paths;
    paths.reserve(m.images.size());
    for (const auto& im : m.images) paths.push_back(image_path(m, im.file));
    return paths;
}

namespace {

// The grid the inner products run on: the screen itself for rectified planar images, or a
// regular grid the images are resampled onto (the screen plane for a homography; the M
// cylinder, in arc length and height, for the cylindrical rig).
struct Grid {
    std::array<double, 2> size{{0, 0}}, center{{0, 0}};
    std::array<int, 2> pixels{{0, 0}};
};

// Bilinear sample of a camera image at continuous pixel coordinates (x, y) (pixel centres
// at i + ½), channel ch; false outside the image.
bool bilinear(const std::vector<float>& img, int W, int H, int nc, double x, double y, int ch,
              double& out) {
    const double fx = x - 0.5, fy = y - 0.5;
    if (!(fx >= -0.5) || !(fy >= -0.5) || !(fx <= W - 0.5) || !(fy <= H - 0.5)) return false;
    const int x0 = std::clamp(int(std::floor(fx)), 0, W - 1),
              y0 = std::clamp(int(std::floor(fy)), 0, H - 1);
    const int x1 = std::min(x0 + 1, W - 1), y1 = std::min(y0 + 1, H - 1);
    const double ax = std::clamp(fx - x0, 0.0, 1.0), ay = std::clamp(fy - y0, 0.0, 1.0);
    auto at = [&](int xx, int yy) {
        return double(img[(std::size_t(yy) * std::size_t(W) + std::size_t(xx)) * std::size_t(nc) +
                          std::size_t(ch)]);
    };
    out = (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x1, y0)) +
          ay * ((1 - ax) * at(x0, y1) + ax * at(x1, y1));
    return true;
}

// Screen-plane point (s, t) → continuous pixel coordinates of the camera image.
struct PlaneToPixel {
    bool homography = false;
    std::array<double, 9> inv{};  // screen → pixel
    double s0 = 0, t1 = 0, px = 1, py = 1;
    void operator()(double s, double t, double& x, double& y) const {
        if (homography) {
            const double w = inv[6] * s + inv[7] * t + inv[8];
            x = (inv[0] * s + inv[1] * t + inv[2]) / w;
            y = (inv[3] * s + inv[4] * t + inv[5]) / w;
        } else {
            x = (s - s0) / px;
            y = (t1 - t) / py;
        }
    }
};

std::array<double, 9> inverse3(const std::array<double, 9>& m) {
    const double a = m[0], b = m[1], c = m[2], d = m[3], e = m[4], f = m[5], g = m[6], h = m[7],
                 i = m[8];
    const double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    const double det = a * A + b * B + c * C;
    return {A / det, -(b * i - c * h) / det, (b * f - c * e) / det,
            B / det, (a * i - c * g) / det,  -(a * f - c * d) / det,
            C / det, -(a * h - b * g) / det, (a * e - b * d) / det};
}

// The geometry of one conversion, from its manifest: the four bases, the camera images'
// size and how their pixels map to the screen, and the grid the inner products run on.
struct Plan {
    const Manifest& man;
    const std::string& manifest_path;
    int gu, gv;  // filter positions
    UniformBSpline su, sv;
    bool cylindrical, resample, curved_screen;
    int CW, CH;  // the camera images' size
    PlaneToPixel to_pixel;
    double RS, RM;
    Grid grid;
    int pm;  // the screen basis's degree
    UniformBSpline ms, mt;
    int W, H;  // the grid's pixels
    double px, py;
    PixelIntegrals ax, ay;
    double filter_plane_r;
    std::size_t NK, NL, block;

    Plan(const Manifest& m, const std::string& path);
    std::array<std::size_t, 4> counts() const { return {std::size_t(gu), std::size_t(gv), NK, NL}; }
    std::size_t per_channel() const { return std::size_t(gu) * std::size_t(gv) * block; }
};

PlaneToPixel plane_to_pixel(const Manifest& man) {
    PlaneToPixel to_pixel;
    to_pixel.homography = man.mapping == "homography";
    if (to_pixel.homography) to_pixel.inv = inverse3(man.homography);
    to_pixel.s0 = man.screen_center_m[0] - 0.5 * man.screen_size_m[0];
    to_pixel.t1 = man.screen_center_m[1] + 0.5 * man.screen_size_m[1];
    to_pixel.px = man.screen_size_m[0] / man.screen_pixels[0];
    to_pixel.py = man.screen_size_m[1] / man.screen_pixels[1];
    return to_pixel;
}

// The inner-product grid: the screen, or for the cylindrical rig the part of M the
// screens cover at every filter angle (arc length s = R_M·φ, height t), at the screen's
// pixel size.
Grid inner_product_grid(const Manifest& man, const UniformBSpline& su, double pixel) {
    Grid grid{man.screen_size_m, man.screen_center_m, man.screen_pixels};
    if (man.configuration != "cylindrical") return grid;
    const double RS = man.radius_s_m, RM = man.radius_m_m;
    const bool curved = man.screen_shape == "curved";
    const double lo = man.screen_center_m[0] - 0.5 * man.screen_size_m[0],
                 hi = man.screen_center_m[0] + 0.5 * man.screen_size_m[0];
    const double a_lo = curved ? lo / RM : std::atan2(lo, RM);
    const double a_hi = curved ? hi / RM : std::atan2(hi, RM);
    const double s_lo = RM * (su.centre(0) / RS + a_lo),
                 s_hi = RM * (su.centre(su.count() - 1) / RS + a_hi);
    const int ns = int(std::ceil((s_hi - s_lo) / pixel));
    grid.pixels = {ns, man.screen_pixels[1]};
    grid.size = {ns * pixel, man.screen_size_m[1]};
    grid.center = {0.5 * (s_lo + s_hi), man.screen_center_m[1]};
    return grid;
}

// The M basis along axis a: the largest centred grid whose complete region lies on the grid.
UniformBSpline screen_basis(const Manifest& man, const Grid& grid, int a,
                            const std::string& manifest_path) {
    const int pm = man.screen_degree;
    const double h = man.screen_spacing_m[std::size_t(a)], w = grid.size[std::size_t(a)];
    const double n = std::floor((w - (pm - 1) * h) / h) + 1;
    if (!(n >= 1))
        throw Error("reconstruction spacing larger than the screen", manifest_path,
                    "reconstruction.spacing_m");
    return UniformBSpline(pm, h, grid.center[std::size_t(a)] - 0.5 * (n - 1) * h, std::size_t(n));
}

Plan::Plan(const Manifest& m, const std::string& path)
    : man(m),
      manifest_path(path),
      gu(m.filter_grid[0]),
      gv(m.filter_grid[1]),
      su(m.filter_degree, m.filter_spacing_m[0], m.filter_origin_m[0], std::size_t(gu)),
      sv(m.filter_degree, m.filter_spacing_m[1], m.filter_origin_m[1], std::size_t(gv)),
      cylindrical(m.configuration == "cylindrical"),
      resample(cylindrical || m.mapping == "homography"),
      curved_screen(cylindrical && m.screen_shape == "curved"),
      CW(m.mapping == "homography" ? m.camera_pixels[0] : m.screen_pixels[0]),
      CH(m.mapping == "homography" ? m.camera_pixels[1] : m.screen_pixels[1]),
      to_pixel(plane_to_pixel(m)),
      RS(m.radius_s_m),
      RM(m.radius_m_m),
      grid(inner_product_grid(m, su, to_pixel.px)),
      pm(m.screen_degree),
      ms(screen_basis(m, grid, 0, path)),
      mt(screen_basis(m, grid, 1, path)),
      W(grid.pixels[0]),
      H(grid.pixels[1]),
      px(grid.size[0] / W),
      py(grid.size[1] / H),
      ax(pixel_integrals(ms, grid.center[0] - 0.5 * grid.size[0], px, W, false)),
      ay(pixel_integrals(mt, grid.center[1] + 0.5 * grid.size[1], py, H, true)),
      filter_plane_r(m.filter_position == "inner"
                         ? RS * std::cos(0.5 * (m.filter_degree + 1) * m.filter_spacing_m[0] / RS)
                         : RS),
      NK(ms.count()),
      NL(mt.count()),
      block(NK * NL) {}

// Resample one camera image onto the inner-product grid. Homography: each grid cell's
// centre is mapped into the camera image (irradiance values, so no Jacobian). Cylinder:
// each cell centre q on M is pulled back along the line from the filter's centre c to
// the screen plane tangent to M at this filter angle, and the value scaled by
// λ = (cos θ_M / |q − c|²) / (cos θ_1 / |p − c|²), the ratio of the geometric terms on M
// and on the plane for that ray (the report's Eq. 10 correction, exact on the ray from
// the filter's centre; see docs/CYLINDRICAL.md for its direction).
std::vector<float> resampled(const Plan& p, const std::vector<float>& cam, int nc,
                             const ManifestImage& im) {
    const int W = p.W, H = p.H;
    const double RM = p.RM;
    std::vector<float> out(std::size_t(W) * std::size_t(H) * std::size_t(nc), 0.0f);
    const double s_left = p.grid.center[0] - 0.5 * p.grid.size[0],
                 t_top = p.grid.center[1] + 0.5 * p.grid.size[1];
    const double phi = p.cylindrical ? p.su.centre(std::size_t(im.index[0])) / p.RS : 0.0;
    const double nx = std::sin(phi), nz = std::cos(phi), ex = std::cos(phi), ez = -std::sin(phi);
    const double cx = p.filter_plane_r * nx, cz = p.filter_plane_r * nz,
                 cy = p.cylindrical ? p.sv.centre(std::size_t(im.index[1])) : 0.0;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double gs = s_left + (x + 0.5) * p.px, gt = t_top - (y + 0.5) * p.py;
            double ps = gs, pt = gt, lambda = 1.0;
            if (p.cylindrical && p.curved_screen) {
                ps = gs - RM * phi;  // the screen is M: arc length from φ_m, height
            } else if (p.cylindrical) {
                const double a = gs / RM;
                if (std::fabs(a - phi) > 0.5 * M_PI) continue;
                const double qx = RM * std::sin(a), qz = RM * std::cos(a), qy = gt;
                const double dxr = qx - cx, dyr = qy - cy, dzr = qz - cz;
                const double dn = dxr * nx + dzr * nz;
                if (!(dn > 0)) continue;
                const double k =
                    (RM - (cx * nx + cz * nz)) / dn;  // c + k (q − c) lies on the screen plane
                const double len = std::sqrt(dxr * dxr + dyr * dyr + dzr * dzr);
                const double cos1 = dn / len, cosm = (dxr * std::sin(a) + dzr * std::cos(a)) / len;
                lambda = k * k * cosm / cos1;
                ps = (cx + k * dxr) * ex + (cz + k * dzr) * ez;
                pt = cy + k * dyr;
            }
            double ix = 0, iy = 0;
            p.to_pixel(ps, pt, ix, iy);
            for (int ch = 0; ch < nc; ++ch) {
                double v = 0;
                if (!bilinear(cam, p.CW, p.CH, nc, ix, iy, ch, v)) break;
                out[(std::size_t(y) * std::size_t(W) + std::size_t(x)) * std::size_t(nc) +
                    std::size_t(ch)] = float(lambda * v);
            }
        }
    return out;
}

// The manifest's image size, or the error naming both.
void check_image_size(const Plan& p, const std::string& path, long long w, long long h) {
    if (w != p.CW || h != p.CH)
        throw Error("image size differs from the manifest", path, "pixels",
                    std::to_string(p.CW) + "x" + std::to_string(p.CH),
                    std::to_string(w) + "x" + std::to_string(h));
}

// An OpenEXR camera image through OpenEXR's own API, into `img` (resized): the one channel
// of a single-channel image, or R, G, B of an RGB(A) one, as float. False, with nothing
// read, for a file this path leaves to OpenImageIO: not OpenEXR, deep, multi-part, or other
// channels (OpenImageIO reads or refuses those with its own errors). OpenImageIO's layer
// over the same decoder cost a quarter of the paper preset's conversion (bench_convert:
// 4.0 s to read its images through OIIO, 3.2 s through OpenEXR; issue 32).
bool read_exr_image(const Plan& p, const std::string& path, std::vector<float>& img, int& nc) {
    bool tiled = false, deep = false, multipart = false;
    if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multipart) || deep || multipart)
        return false;
    try {
        Imf::InputFile in(path.c_str(), 1);
        const Imath::Box2i dw = in.header().dataWindow();
        const Imf::ChannelList& channels = in.header().channels();
        std::vector<std::string> names;
        for (auto it = channels.begin(); it != channels.end(); ++it) names.emplace_back(it.name());
        const auto has = [&](const char* n) {
            return std::find(names.begin(), names.end(), n) != names.end();
        };
        std::vector<std::string> use;
        if (names.size() == 1)
            use = names;
        else if ((names.size() == 3 || (names.size() == 4 && has("A"))) && has("R") && has("G") &&
                 has("B"))
            use = {"R", "G", "B"};
        else
            return false;
        // The header's size against the manifest before the pixels are allocated.
        check_image_size(p, path, (long long)dw.max.x - dw.min.x + 1,
                         (long long)dw.max.y - dw.min.y + 1);
        nc = int(use.size());
        img.resize(std::size_t(p.CW) * std::size_t(p.CH) * std::size_t(nc));
        Imf::FrameBuffer fb;
        const std::size_t xs = sizeof(float) * std::size_t(nc), ys = xs * std::size_t(p.CW);
        for (int c = 0; c < nc; ++c)
            fb.insert(use[std::size_t(c)],
                      Imf::Slice::Make(Imf::FLOAT, img.data() + c, dw, xs, ys));
        in.setFrameBuffer(fb);
        in.readPixels(dw.min.y, dw.max.y);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {  // OpenEXR's Iex exceptions: a corrupt or short file
        throw Error(std::string("cannot decode image: ") + e.what(), path);
    }
    return true;
}

// One camera image, checked against the manifest: its size and channels (nc: 1 or 3), into
// `img` (resized).
void read_camera_image(const Plan& p, const std::string& path, std::vector<float>& img, int& nc) {
    // Only regular files: an image path to /dev/zero or a FIFO hung the converter. Any size:
    // the decoded image is checked against the manifest's pixels before it is read.
    input_file_size(path, "image", UINT64_MAX);
    if (read_exr_image(p, path, img, nc)) return;
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error("cannot read image: " + OIIO::geterror(), path);
    const OIIO::ImageSpec& spec = in->spec();
    check_image_size(p, path, spec.width, spec.height);
    nc = spec.nchannels >= 3 ? 3 : 1;
    if (spec.nchannels != 1 && spec.nchannels != 3 && spec.nchannels != 4)
        throw Error("images must have 1 (Y) or 3 (RGB) channels", path, "channels", "1 or 3",
                    std::to_string(spec.nchannels));
    img.resize(std::size_t(p.CW) * std::size_t(p.CH) * std::size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, img.data()))
        throw Error("cannot decode image: " + in->geterror(), path);
}

// What the pixels of one image hold besides finite values in range.
struct PixelScan {
    std::uint64_t nonfinite = 0, negative = 0, saturated = 0;
    std::size_t first_bad = 0, first_negative = 0;
};

PixelScan scan_pixels(const std::vector<float>& img, double saturation) {
    PixelScan r;
    r.first_bad = r.first_negative = img.size();
    for (std::size_t i = 0; i < img.size(); ++i) {
        if (!std::isfinite(img[i])) {
            if (r.first_bad == img.size()) r.first_bad = i;
            ++r.nonfinite;
        } else if (img[i] < 0) {
            if (r.first_negative == img.size()) r.first_negative = i;
            ++r.negative;
        } else if (saturation > 0 && img[i] >= saturation) {
            ++r.saturated;
        }
    }
    return r;
}

// "(x, y)" of sample i of an image `width` pixels wide with nc channels.
std::string pixel_name(std::size_t i, int nc, int width) {
    return "(" + std::to_string((i / std::size_t(nc)) % std::size_t(width)) + ", " +
           std::to_string((i / std::size_t(nc)) / std::size_t(width)) + ")";
}

// Separable exact inner products of one (resampled) image with the M basis, scaled, added
// to `out` ([k][l] for filter position (m, n) of channel ch: c + offset):
// T[y][k] = Σ_x E·a_k(x), then C[k][l] = Σ_y T[y][k]·b_l(y).
void add_inner_products(const Plan& p, const std::vector<float>& img, int nc, int ch, double scale,
                        double* out) {
    const std::size_t NK = p.NK, NL = p.NL;
    std::vector<double> T(std::size_t(p.H) * NK, 0.0);
    for (int y = 0; y < p.H; ++y) {
        const float* row =
            img.data() + std::size_t(y) * std::size_t(p.W) * std::size_t(nc) + std::size_t(ch);
        double* t = T.data() + std::size_t(y) * NK;
        for (int x = 0; x < p.W; ++x) {
            const double e = row[std::size_t(x) * std::size_t(nc)];
            if (e == 0.0) continue;
            const std::ptrdiff_t k0 = p.ax.first[std::size_t(x)];
            const double* v = p.ax.values.data() + std::size_t(x) * std::size_t(p.ax.width);
            for (int q = 0; q < p.ax.width; ++q) {
                const std::ptrdiff_t k = k0 + q;
                if (k >= 0 && k < std::ptrdiff_t(NK)) t[k] += e * v[q];
            }
        }
    }
    for (int y = 0; y < p.H; ++y) {
        const double* t = T.data() + std::size_t(y) * NK;
        const std::ptrdiff_t l0 = p.ay.first[std::size_t(y)];
        const double* v = p.ay.values.data() + std::size_t(y) * std::size_t(p.ay.width);
        for (int q = 0; q < p.ay.width; ++q) {
            const std::ptrdiff_t l = l0 + q;
            if (l < 0 || l >= std::ptrdiff_t(NL) || v[q] == 0.0) continue;
            for (std::size_t k = 0; k < NK; ++k)
                out[k * NL + std::size_t(l)] += scale * v[q] * t[k];
        }
    }
}

// The measurements of every image: inner products with the basis, and what their pixels
// held that the report warns about.
struct Measurements {
    int channels = 0;
    std::vector<double> c;  // [channel][m][n][k][l]
    std::uint64_t negative = 0, saturated = 0;
    std::vector<std::string> negative_images, saturated_images;
};

Measurements measure(const Plan& p, const ConvertOptions& opt, Progress& bar) {
    Measurements r;
    std::mutex lock;
    auto process = [&](const ManifestImage& im) {
        const std::string path = image_path(p.man, im.file);
        int nc = 0;
        std::vector<float> img;
        read_camera_image(p, path, img, nc);
        {
            std::lock_guard<std::mutex> g(lock);
            if (r.channels == 0) {
                // The tensor first, then the channel count: if the allocation fails, no other
                // thread may find channels set and write into an empty buffer.
                r.c.assign(std::size_t(nc) * p.per_channel(), 0.0);
                r.channels = nc;
            } else if (r.channels != nc) {
                throw Error("images mix channel counts", path, "channels",
                            std::to_string(r.channels), std::to_string(nc));
            }
        }
        const PixelScan scan = scan_pixels(img, p.man.saturation);
        if (scan.nonfinite)
            throw Error("image has non-finite pixels", path, "pixels", "finite values",
                        std::to_string(scan.nonfinite) +
                            " NaN/Inf, first at (x, y) = " + pixel_name(scan.first_bad, nc, p.CW));
        if (scan.negative || scan.saturated) {
            std::lock_guard<std::mutex> g(lock);
            r.negative += scan.negative;
            r.saturated += scan.saturated;
            if (scan.negative)
                r.negative_images.push_back(im.file + " (" + std::to_string(scan.negative) +
                                            ", first at " +
                                            pixel_name(scan.first_negative, nc, p.CW) + ")");
            if (scan.saturated)
                r.saturated_images.push_back(im.file + " (" + std::to_string(scan.saturated) + ")");
        }
        std::vector<float> resampled_img;
        if (p.resample) resampled_img = resampled(p, img, nc, im);
        const std::vector<float>& used = p.resample ? resampled_img : img;
        const double scale = p.man.calibration / im.exposure_s;
        for (int ch = 0; ch < nc; ++ch)
            add_inner_products(
                p, used, nc, ch, scale,
                r.c.data() + ((std::size_t(ch) * std::size_t(p.gu) + std::size_t(im.index[0])) *
                                  std::size_t(p.gv) +
                              std::size_t(im.index[1])) *
                                 p.block);
        bar.add(1);
    };
    try {
        parallel_chunks(p.man.images.size(), opt.threads,
                        [&](int, std::uint64_t i) { process(p.man.images[std::size_t(i)]); });
    } catch (const Cancelled&) {
        throw;
    } catch (const Error& e) {
        throw Error(std::string("conversion stopped, nothing written: ") + e.what(),
                    p.manifest_path);
    } catch (const std::bad_alloc& e) {
        throw Error(std::string("conversion stopped, nothing written: ") + e.what(),
                    p.manifest_path);
    }  // anything else (a progress handler's own exception) reaches the caller as it is
    bar.finish();
    return r;
}

// The dual along t, s (M) then v, u (S), per channel: L = G⁻¹ c on every axis.
std::vector<double> apply_duals(const Plan& p, const std::string& dual,
                                const std::vector<double>& c, int channels) {
    const std::array<std::size_t, 4> n = p.counts();
    const std::vector<std::size_t> shape(n.begin(), n.end());
    const std::size_t per = p.per_channel();
    std::vector<double> L = c;
    const auto d0 = make_dual(dual, p.man.filter_degree, p.man.filter_spacing_m[0], n[0]);
    const auto d1 = make_dual(dual, p.man.filter_degree, p.man.filter_spacing_m[1], n[1]);
    const auto d2 = make_dual(dual, p.pm, p.man.screen_spacing_m[0], n[2]);
    const auto d3 = make_dual(dual, p.pm, p.man.screen_spacing_m[1], n[3]);
    for (int ch = 0; ch < channels; ++ch) {
        double* base = L.data() + std::size_t(ch) * per;
        apply_along_axis(*d3, base, shape, 3);
        apply_along_axis(*d2, base, shape, 2);
        apply_along_axis(*d1, base, shape, 1);
        apply_along_axis(*d0, base, shape, 0);
    }
    return L;
}

// Round trip of channel 0: re-filter L with the primary basis (G along every axis) and
// compare with c; max |G⁴·L − c| / max |c|.
double roundtrip_residual(const Plan& p, const std::vector<double>& L,
                          const std::vector<double>& c) {
    const std::array<std::size_t, 4> n = p.counts();
    const std::vector<std::size_t> shape(n.begin(), n.end());
    const std::size_t per = p.per_channel();
    std::vector<double> r(L.begin(), L.begin() + std::ptrdiff_t(per));
    const SymmetricBandMatrix<double> g[4] = {
        gram_matrix(p.man.filter_degree, p.man.filter_spacing_m[0], n[0]),
        gram_matrix(p.man.filter_degree, p.man.filter_spacing_m[1], n[1]),
        gram_matrix(p.pm, p.man.screen_spacing_m[0], n[2]),
        gram_matrix(p.pm, p.man.screen_spacing_m[1], n[3])};
    for (int a = 0; a < 4; ++a) {
        const AxisLayout lay = axis_layout(shape, a);
        std::vector<double> line(lay.n), out(lay.n);
        for (std::size_t o = 0; o < lay.outer; ++o)
            for (std::size_t in = 0; in < lay.inner; ++in) {
                double* p0 = r.data() + o * lay.n * lay.inner + in;
                for (std::size_t i = 0; i < lay.n; ++i) line[i] = p0[i * lay.inner];
                g[a].multiply(line.data(), out.data());
                for (std::size_t i = 0; i < lay.n; ++i) p0[i * lay.inner] = out[i];
            }
    }
    double num = 0, den = 0;
    for (std::size_t i = 0; i < per; ++i) {
        num = std::max(num, std::fabs(r[i] - c[i]));
        den = std::max(den, std::fabs(c[i]));
    }
    return den > 0 ? num / den : 0.0;
}

// The bases the file is written on and their counts: the measurement's, or the ones the
// non-negative projection chose (refined).
struct FileBases {
    std::vector<UniformBSpline> B;
    std::array<std::size_t, 4> N{};
    std::size_t per = 0;  // coefficients per channel
};

// The non-negative projection: per channel, from the measurements c and the exact L,
// onto the (refined) bases it chooses; L is replaced by its coefficients.
FileBases project_nonnegative(const Plan& p, const ConvertOptions& opt, const Measurements& m,
                              std::vector<double>& L, ConvertReport& rep) {
    if (opt.dual != "exact")
        throw InvalidArgument(
            "dual", "'exact' with the non-negative projection (it starts from the exact dual)",
            opt.dual);
    const std::array<UniformBSpline, 4> bases = {p.su, p.sv, p.ms, p.mt};
    // A basis around the whole circle wraps (its functions straddle the seam); its
    // refinement would not. Refused by name rather than written wrong.
    if (p.cylindrical &&
        (std::fabs(p.su.count() * p.su.spacing() - 2 * M_PI * p.RS) <= 1e-9 * p.RS ||
         std::fabs(p.ms.count() * p.ms.spacing() - 2 * M_PI * p.RM) <= 1e-9 * p.RM))
        throw InvalidArgument("nonnegative",
                              "a cylindrical acquisition that does not cover the whole circle",
                              "a basis around the whole circle (its refinement would not wrap)");
    const std::size_t per = p.per_channel();
    FileBases fb;
    std::vector<double> out;
    // The solver runs on the conversion's thread count (the one rule: the CLI and Python
    // set only ConvertOptions::threads).
    NonnegativeSettings settings = opt.nonnegative_settings;
    settings.threads = opt.threads;
    for (int ch = 0; ch < m.channels; ++ch) {
        NonnegativeField f = nonnegative_field(bases, m.c.data() + std::size_t(ch) * per,
                                               L.data() + std::size_t(ch) * per, settings);
        if (ch == 0) {
            rep.solve = f.report;
            fb.B.assign(f.bases.begin(), f.bases.end());
            for (int a = 0; a < 4; ++a) fb.N[std::size_t(a)] = f.bases[std::size_t(a)].count();
            fb.per = f.coefficients.size();
            out.reserve(fb.per * std::size_t(m.channels));
        }
        out.insert(out.end(), f.coefficients.begin(), f.coefficients.end());
    }
    L = std::move(out);
    rep.nonnegative = true;
    return fb;
}

// The report's statistics on channel 0: flux, the share of negative coefficients, the
// share of |L| on border functions (and its warning).
void add_statistics(const FileBases& fb, const std::vector<double>& L, ConvertReport& rep) {
    const auto& B = fb.B;
    const double h4 = B[0].spacing() * B[1].spacing() * B[2].spacing() * B[3].spacing();
    const std::size_t NU = fb.N[0], NV = fb.N[1], NS = fb.N[2], NT = fb.N[3];
    std::size_t negc = 0;
    double abs_all = 0, abs_border = 0, flux = 0;
    for (std::size_t m = 0; m < NU; ++m)
        for (std::size_t n = 0; n < NV; ++n)
            for (std::size_t k = 0; k < NS; ++k)
                for (std::size_t l = 0; l < NT; ++l) {
                    const double v = L[((m * NV + n) * NS + k) * NT + l];
                    negc += v < 0;
                    flux += v;
                    abs_all += std::fabs(v);
                    if (m == 0 || n == 0 || k == 0 || l == 0 || m + 1 == NU || n + 1 == NV ||
                        k + 1 == NS || l + 1 == NT)
                        abs_border += std::fabs(v);
                }
    rep.counts = {std::int64_t(NU), std::int64_t(NV), std::int64_t(NS), std::int64_t(NT)};
    rep.flux = flux * h4;
    rep.negative_fraction = double(negc) / double(fb.per);
    rep.border_energy_fraction = abs_all > 0 ? abs_border / abs_all : 0.0;
    if (rep.border_energy_fraction > 0.01)
        rep.warnings.push_back(
            "coverage: " + std::to_string(100 * rep.border_energy_fraction) +
            "% of |L| sits in border basis functions; the source's footprint reaches a grid edge");
}

// The first five of `images`, sorted, then "…" if there are more.
std::string first_images(std::vector<std::string> images) {
    std::sort(images.begin(), images.end());
    std::string list;
    for (std::size_t i = 0; i < images.size() && i < 5; ++i) list += (i ? ", " : "") + images[i];
    if (images.size() > 5) list += ", …";
    return list;
}

// The warnings on negative and saturated pixels.
void add_pixel_warnings(const Measurements& m, double saturation, ConvertReport& rep) {
    rep.negative_pixels = m.negative;
    if (m.negative)
        rep.warnings.push_back(std::to_string(m.negative) + " negative pixels (noise?) in " +
                               std::to_string(m.negative_images.size()) +
                               " images were kept as measured: " + first_images(m.negative_images));
    rep.saturated_pixels = m.saturated;
    if (m.saturated)
        rep.warnings.push_back(
            std::to_string(m.saturated) + " saturated pixels (>= " + std::to_string(saturation) +
            ") in " + std::to_string(m.saturated_images.size()) +
            " images: " + first_images(m.saturated_images) +
            "; their irradiance is a lower bound, so the coefficients there are too");
}

// The header of the converted file.
NflHeader conversion_header(const Plan& p, const FileBases& fb, int channels,
                            const ConvertOptions& opt) {
    const Manifest& man = p.man;
    const auto& B = fb.B;
    NflHeader hd;
    if (p.cylindrical) {
        hd.configuration = Configuration::Cylindrical;
        hd.cylindrical = {{{0, 0, 0}}, {{0, 1, 0}}, {{0, 0, 1}}, p.RS, p.RM};
    } else {
        hd.configuration = Configuration::Planar;
        hd.planar = {man.filter_z_m, man.screen_z_m};
    }
    hd.basis_s = {B[0].degree(),
                  {{B[0].spacing(), B[1].spacing()}},
                  {{B[0].origin(), B[1].origin()}},
                  {{std::int64_t(fb.N[0]), std::int64_t(fb.N[1])}}};
    hd.basis_m = {B[2].degree(),
                  {{B[2].spacing(), B[3].spacing()}},
                  {{B[2].origin(), B[3].origin()}},
                  {{std::int64_t(fb.N[2]), std::int64_t(fb.N[3])}}};
    hd.channels =
        channels == 3 ? std::vector<std::string>{"R", "G", "B"} : std::vector<std::string>{"Y"};
    hd.units = man.units == "photometric" ? Units::Photometric : Units::Radiometric;
    hd.provenance.software = "nearfield " NEARFIELD_VERSION_STRING;
    hd.provenance.manifest_hash = manifest_hash(p.manifest_path);
    hd.provenance.dual_method = opt.dual == "exact" ? "exact" : "taps";
    hd.provenance.dual_taps = opt.dual == "exact" ? 0 : std::atoi(opt.dual.c_str() + 5);
    hd.provenance.nonnegative = opt.nonnegative;
    hd.sample_type = opt.sample_type;
    return hd;
}

// An acquisition whose images hold no light (every pixel 0 or below: a rig that traced no
// rays, a lens cap) would become a light field of flux 0, readable and useless: refused.
void check_some_light(const Measurements& m, const Manifest& man, const std::string& path) {
    if (std::any_of(m.c.begin(), m.c.end(), [](double v) { return v > 0; })) return;
    throw Error("the acquisition holds no light", path, "images",
                "some light: a pixel above 0 in some image",
                "every pixel 0 or below in all " + std::to_string(man.images.size()) + " images");
}

}  // namespace

ConvertReport convert_acquisition(const std::string& manifest_path, const std::string& out_nfl,
                                  const ConvertOptions& opt) {
    check_nonnegative_settings(opt.nonnegative_settings);  // given, used or not
    const Manifest man = read_manifest(manifest_path);
    // Before any work: the light field may replace neither the manifest nor an image.
    OutputPlan files;
    files.input(manifest_path, "the manifest");
    for (const std::string& p : manifest_image_paths(man))
        files.input(p, "an image of the manifest");
    files.output(out_nfl, "the light field").check();
    Progress bar("convert", man.images.size(), "images");
    const Plan plan(man, manifest_path);
    const Measurements m = measure(plan, opt, bar);
    check_some_light(m, man, manifest_path);
    ConvertReport rep;
    std::vector<double> L = apply_duals(plan, opt.dual, m.c, m.channels);
    rep.roundtrip_residual = roundtrip_residual(plan, L, m.c);
    FileBases fb{{plan.su, plan.sv, plan.ms, plan.mt}, plan.counts(), plan.per_channel()};
    if (opt.nonnegative) fb = project_nonnegative(plan, opt, m, L, rep);
    rep.images = int(man.images.size());
    add_statistics(fb, L, rep);
    add_pixel_warnings(m, man.saturation, rep);
    NflHeader hd = conversion_header(plan, fb, m.channels, opt);
    if (opt.nonnegative)
        record_solver(rep.solve, hd.provenance);  // the solver's report (channel 0)
    const NflHeader written = write_nfl(out_nfl, hd, mosaic_from_blocks(hd, L.data(), m.channels));
    rep.min_coefficient = written.min_coefficient;
    rep.abs_flux_ratio = written.abs_flux_ratio;
    rep.seconds = bar.seconds();
    return rep;
}

}  // namespace nearfield

#pragma once
/// \file light_field.h
/// The runtime view of a .nfl file: radiance along rays, flux, and the exact separable
/// integrals that give wall irradiance and far-field intensity (docs/DESIGN.md §2, §5).
/// Planar and cylindrical configurations throughout: the wall and far-field integrals are
/// exact (B-spline overlap integrals) for planar files and Gauss–Legendre quadrature over S
/// for cylindrical ones.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "nearfield/bspline.h"
#include "nearfield/error.h"
#include "nearfield/format/header.h"
#include "nearfield/geometry.h"
#include "nearfield/vec3.h"

namespace nearfield {

/// A .nfl light field in memory: radiance, flux, wall irradiance, far field and the
/// geometry of its bases. Immutable after construction; every member is const and may be
/// called from any number of threads at once.
class LightField {
  public:
    /// Takes the file's header and coefficients (moved in). Throws Error for a
    /// configuration this runtime does not evaluate yet.
    explicit LightField(NflFile file);
    /// read_nfl + constructor.
    static LightField load(const std::string& path);

    const NflHeader& header() const noexcept { return m_header; }
    bool planar() const noexcept { return m_planar; }
    /// The two-plane geometry; throws Error for a cylindrical file.
    const PlanarRig& rig() const;
    /// The two-cylinder geometry; throws Error for a planar file.
    const CylindricalRig& cylinders() const;
    /// The ray from (u, v) on S to (s, t) on M, in either configuration.
    Ray ray(double u, double v, double s, double t) const noexcept;
    /// Crossing coordinates (u, v, s, t) of a ray and its geometric term g; false for rays
    /// outside the measured set.
    bool crossing(const Ray& ray, double coords[4], double& g) const noexcept;
    /// Basis of axis a: 0 = u, 1 = v (on S), 2 = s, 3 = t (on M).
    const UniformBSpline& basis(int a) const { return m_basis.at(std::size_t(a)); }
    int channels() const noexcept { return int(m_header.channels.size()); }
    /// The smallest coefficient over all channels: ≥ 0 means L̃ ≥ 0 everywhere (the
    /// B-splines are non-negative), as the non-negative projection guarantees.
    double min_coefficient() const noexcept { return m_min_coefficient; }
    /// Σ|c| / Σc over all channels: 1 for a non-negative file; what a consumer that draws
    /// from |L| carries in excess (0 when Σc ≤ 0).
    double abs_flux_ratio() const noexcept { return m_abs_flux_ratio; }
    bool nonnegative() const noexcept { return m_min_coefficient >= 0; }
    /// Throws InvalidArgument unless 0 ≤ channel < channels(): the one rule for every call
    /// (and binding) that takes a channel.
    void check_channel(int channel) const;

    /// The coefficients of channel c, [m][n][k][l] contiguous (count(0)…count(3)), the
    /// buffer the runtime evaluates from; valid while this LightField lives.
    const float* coefficient_data(int c = 0) const { return m_coef.at(std::size_t(c)).data(); }

    /// Coefficient L_mnkl of channel c (W·m⁻⁴ or lm·m⁻⁴).
    /// Throws InvalidArgument for an index or channel outside the file.
    float coefficient(int m, int n, int k, int l, int c = 0) const {
        check_channel(c);
        const int idx[4] = {m, n, k, l};
        for (int a = 0; a < 4; ++a)
            if (idx[a] < 0 || std::size_t(idx[a]) >= m_n[std::size_t(a)])
                throw InvalidArgument("index",
                                      "0 … " + std::to_string(m_n[std::size_t(a)] - 1) +
                                          " on axis " + std::to_string(a),
                                      std::to_string(idx[a]));
        return m_coef[std::size_t(c)][index(m, n, k, l)];
    }

    /// Radiance along a ray of the luminaire frame (W·m⁻²·sr⁻¹, or cd·m⁻²): Σ over the
    /// (p+1)⁴ non-zero terms of L·Φ·Φ·Φ·Φ / g. Zero for rays outside the measured set
    /// (not travelling towards +z, or crossing S or M outside the bases' support), for
    /// non-finite or near-grazing rays, and for a channel the file lacks.
    double radiance(const Ray& ray, int channel = 0) const noexcept;

    /// The |L| mixture: Σ |L_mnkl|·Φ·Φ·Φ·Φ / g, the density (up to Σ|L|h⁴) that the
    /// signed emission sampler draws rays from; ≥ |radiance|.
    double mixture_radiance(const Ray& ray, int channel = 0) const noexcept;

    /// Radiance of `n` rays into out[0…n−1].
    void radiance(const Ray* rays, std::size_t n, double* out, int channel = 0) const noexcept;

    /// Σ coefficients · hS,u hS,v hM,s hM,t (W or lm); 0 for a channel the file lacks.
    double flux(int channel = 0) const noexcept;

    /// Irradiance (W/m² or lx) on the wall plane z = distance_m at points (x, y): the exact
    /// integral of the light field over S for each point (no sampling error).
    /// Values are written row-major, ys outer: out[iy·nx + ix].
    std::vector<double> wall_irradiance(double distance_m, const std::vector<double>& xs,
                                        const std::vector<double>& ys, int channel = 0) const;

    /// The far-field approximation of the same wall: a point source at the origin with the
    /// file's intensity, E = I(ω)·cos θ / d². Same layout as wall_irradiance().
    std::vector<double> far_field_wall(double distance_m, const std::vector<double>& xs,
                                       const std::vector<double>& ys, int channel = 0) const;

    /// How much of what reaches each wall point the file measured, in [0, 1], same layout
    /// as wall_irradiance(): near field, the share of 3 × 3 points spread over the lit part
    /// of S (corners, edge midpoints and centre of support_on_s(0.05)) whose ray to the point
    /// the file covers (covers()); far field
    /// (`far_field` true), 1 where covers_direction() holds for the direction from the
    /// origin, else 0. Below 1 a wall's value is partly "not measured", not darkness.
    std::vector<float> wall_coverage(double distance_m, const std::vector<double>& xs,
                                     const std::vector<double>& ys, bool far_field = false) const;

    /// Far-field intensity (W/sr or cd) in direction `dir` (any length): ∫ L̃ cos θ dA over
    /// S — exact for a planar file (0 unless dir.z > 0), intensity_quadrature() for a
    /// cylindrical one.
    double intensity(Vec3 dir, int channel = 0) const;

    /// Irradiance (W/m² or lx) at point `x` of a surface with unit normal `normal` (the side
    /// facing the luminaire), in either configuration: E = ∫_S L̃(y→x) cos θ_x cos θ_y / r²
    /// dA_y by Gauss–Legendre quadrature over the cells of the S basis (⌈4/p⌉² sub-cells of
    /// (p + 2)² nodes each; only S points whose outward normal faces x emit towards it).
    /// Throws InvalidArgument for a normal that is not finite; a point that is not is 0.
    double irradiance(Vec3 x, Vec3 normal, int channel = 0) const;

    /// Far-field intensity by the same quadrature: I(ω) = ∫_S L̃(y, ω) (n_y·ω) dA_y over the
    /// S points facing ω. Either configuration; intensity() uses it for cylinders.
    double intensity_quadrature(Vec3 dir, int channel = 0) const;

    /// Radiance of the light that travels along `dir` through the point `p` (which may lie
    /// anywhere on that line, e.g. a camera outside the measured volume): what an eye at p
    /// looking along −dir sees of the luminaire. Zero for lines the file does not hold.
    double radiance_through(Vec3 p, Vec3 dir, int channel = 0) const noexcept;

    /// How far S lies from the luminaire frame's origin: z_S for planar files, R_S for
    /// cylindrical ones. Walls and receivers closer than this are not lit by the file.
    double s_distance() const noexcept { return m_planar ? m_rig.z_s() : m_cyl->radius_s(); }

    /// Coverage: whether the file holds the light along a ray — it crosses S and M inside
    /// the bases' domains. Outside, radiance is 0 because the rig did not measure there, not
    /// because the lamp is dark: consumers should say so (exports count such directions).
    bool covers(const Ray& ray) const noexcept;
    /// Whether some ray of direction `dir` (any length) is covered: the far-field direction
    /// is measured. Planar files: Δ·tan θ within [s_lo − u_hi, s_hi − u_lo] on each axis
    /// (exact). Cylindrical files: a ray from one of 32 × 32 points of the S domain is
    /// covered (sampled).
    bool covers_direction(Vec3 dir) const noexcept;

    /// Axis-aligned box of the rays' origins on S where the basis is complete: the extent of
    /// the luminaire as the file sees it (metres, on S).
    std::array<double, 4> extent_on_s() const noexcept;

    /// Axis-aligned box on S (u_lo, v_lo, u_hi, v_hi, metres) of the filter positions that
    /// carry the light: the smallest range of m and of n holding all but `share_left_out`
    /// of Σ|L| (channel 0), widened by each function's support. The luminous area an
    /// exporter states (the basis's extent is the rig's, not the lamp's).
    std::array<double, 4> support_on_s(double share_left_out = 1e-3) const;

  private:
    struct Empty {};
    explicit LightField(Empty) {}
    // The geometry, bases and quadrature nodes from m_header (the constructors' first step).
    void set_up();
    // m_coef for `channels` channels, zeros.
    void allocate_coefficients(std::size_t channels);
    // m_min_coefficient and m_abs_flux_ratio from m_coef.
    void sign_figures();
    template <bool Abs>
    double evaluate(const Ray& ray, int channel) const noexcept;
    // The planar fast path for equal degrees P = 1…3 on all axes, fully unrolled; returns
    // false (and leaves `out` alone) when the ray's terms reach past the grid's edge, where
    // the general path takes over.
    template <int P, bool Abs>
    bool evaluate_interior(const double coord[4], double inv_g, int channel,
                           double& out) const noexcept;
    // Its two halves: the first coefficient row and the weights of an interior ray, and the
    // contraction; and the batched call built on them (prefetching rays ahead).
    template <int P>
    bool locate_interior(const double coord[4], int channel, const float*& base,
                         double (*w)[P + 1]) const noexcept;
    template <int P, bool Abs>
    double contract_interior(const float* base, const double (*w)[P + 1]) const noexcept;
    template <int P>
    void radiance_batch(const Ray* rays, std::size_t n, double* out, int channel) const noexcept;
    struct OverlapTables;
    struct SNode {
        Vec3 point, normal;
        double weight;
        double u = 0, v = 0;  // the node's coordinates on S
    };
    // The basis functions of axis a non-zero at x (wrapping or folding periodic axes as
    // evaluate() does): their indices and values; returns how many (0: outside the grid).
    int axis_terms(int a, double x, std::size_t* idx, double* w) const noexcept;
    // wall_irradiance() of a cylindrical file: S nodes outer, each contracting its S
    // functions once into an M slice, then every wall point through that slice.
    // far: the far-field wall instead (each point's direction from the origin, the same for
    // every node: Σ w L cos θ_q, times cos θ / r² at the end).
    std::vector<double> cylindrical_wall(double distance_m, const std::vector<double>& xs,
                                         const std::vector<double>& ys, int channel,
                                         bool far = false) const;
    // Quadrature nodes over the S basis's cells, built by the constructor.
    std::vector<SNode> m_s_nodes;
    // Σ_mnkl L_mnkl A[ix]_mk B[iy]_nl for every (ix, iy), the contraction shared by the
    // wall quadrature and the far field.
    std::vector<double> separable_sum(const OverlapTables& t, int channel) const;

    std::size_t index(int m, int n, int k, int l) const noexcept {
        return ((std::size_t(m) * m_n[1] + std::size_t(n)) * m_n[2] + std::size_t(k)) * m_n[3] +
               std::size_t(l);
    }

    NflHeader m_header;
    bool m_planar = true;
    PlanarRig m_rig{0.0, 1.0};
    std::unique_ptr<CylindricalRig> m_cyl;
    // Per axis: the period of the coordinate (2πR for u and s on a cylinder, else 0) and
    // whether the basis wraps around it (covers the full circle: indices taken modulo count).
    double m_period[4] = {0, 0, 0, 0};
    bool m_wrap[4] = {false, false, false, false};
    std::vector<UniformBSpline> m_basis;
    int m_common_degree = -1;
    double m_min_coefficient = 0,
           m_abs_flux_ratio = 0;  // the degree of all four axes if equal, else −1
    double m_origin[4] = {0, 0, 0, 0}, m_inv_spacing[4] = {1, 1, 1, 1};
    std::array<std::size_t, 4> m_n{};
    static constexpr std::size_t kPad = 4;
    std::vector<std::vector<float>> m_coef;  // per channel, [m][n][k][l], then kPad zeros
};

/// The evaluation path of radiance() and its batches, for the whole process: `true` runs
/// the portable code on every CPU; `false` (the default) the AVX2+FMA kernels on CPUs that
/// have them. The two agree to rounding; the switch is for comparisons and for testing the
/// portable path on a machine with AVX2. Safe to call from any thread (an atomic flag);
/// evaluations already running finish on the path they started with.
void set_portable_evaluation(bool portable) noexcept;
/// Whether radiance() uses the AVX2+FMA kernels now (the CPU has them and the portable path
/// is not forced).
bool avx2_evaluation() noexcept;

}  // namespace nearfield

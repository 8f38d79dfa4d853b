#pragma once
/// \file rng.h
/// A small, fast, seedable random-number generator (xoshiro256+, seeded by SplitMix64;
/// Blackman & Vigna, "Scrambled linear pseudorandom number generators", 2021). Streams
/// are split by seeding with (seed, stream) so parallel work is deterministic.

#include <cstdint>

namespace nearfield {

class Rng {
  public:
    explicit Rng(std::uint64_t seed = 1, std::uint64_t stream = 0) {
        std::uint64_t x = seed * 0x9E3779B97F4A7C15ull ^ (stream + 0xD1B54A32D192ED03ull);
        for (auto& s : m_s) s = splitmix(x);
    }
    /// Uniform in [0, 1) with 53 random bits.
    double uniform() noexcept { return double(next() >> 11) * 0x1.0p-53; }
    std::uint64_t next() noexcept {
        const std::uint64_t r = m_s[0] + m_s[3], t = m_s[1] << 17;
        m_s[2] ^= m_s[0];
        m_s[3] ^= m_s[1];
        m_s[1] ^= m_s[2];
        m_s[0] ^= m_s[3];
        m_s[2] ^= t;
        m_s[3] = (m_s[3] << 45) | (m_s[3] >> 19);
        return r;
    }

  private:
    static std::uint64_t splitmix(std::uint64_t& x) {
        std::uint64_t z = (x += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    std::uint64_t m_s[4];
};

}  // namespace nearfield

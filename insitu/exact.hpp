#pragma once
// Exact accumulation. Every analysis accumulator is a signed 128-bit integer: counts, and sums of
// real values quantized to fixed point, q = round(value * 2^F) (round to nearest, ties to even).
// Integer addition is associative and commutative, so partial accumulators from any number of
// simulation or analysis ranks, merged in any order, give bitwise the same totals: results do
// not depend on P, K or message arrival order.
//
// Resolutions (docs/insitu.md):
//   velocity sums   F = 64: resolution 2^-64 m/s (5.4e-20), one sample |v| < 2^62 m/s,
//                   a sum |sum| < 2^63 m/s (9.2e18);
//   volume sums     F = 96: resolution 2^-96 m^3 (1.3e-29), one sample < 2^30 m^3,
//                   a sum < 2^31 m^3 (2.1e9);
//   temperatures    F = 64: resolution 2^-64 K, one sample |T| < 2^62 K, a sum < 2^63 K;
//   heat rates      F = 64: resolution 2^-64 W, one sample |q| < 2^62 W, a sum |sum| < 2^63 W.
// Minima and maxima are kept exactly too (sample_stats_*: count, sum, min, max of quantized
// values; merged by min/max, which is as order-independent as addition).
// A value outside the per-sample range (or not finite) throws NumericalError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "base/error.hpp"

namespace pyrobed::insitu {

__extension__ typedef __int128 Exact; // GCC/Clang extension; __extension__ keeps -Wpedantic quiet

inline constexpr int velocity_bits = 64;
inline constexpr int volume_bits = 96;
inline constexpr int temperature_bits = 64;
inline constexpr int heat_rate_bits = 64;

/// round(value * 2^bits) as an exact integer.
inline Exact quantize(double value, int bits) {
    const double s = std::ldexp(value, bits); // exact: a power-of-two scale
    if (!(std::fabs(s) < 0x1p126))
        throw NumericalError("in-situ analysis: value " + std::to_string(value) +
                             " is outside the fixed-point range (|value| < 2^" +
                             std::to_string(126 - bits) + ") or not finite");
    return static_cast<Exact>(std::nearbyint(s));
}

/// The real value of a fixed-point integer (one rounding: int128 -> double is correctly rounded).
inline double dequantize(Exact q, int bits) {
    return std::ldexp(static_cast<double>(q), -bits);
}

/// Four accumulator cells [count, sum, min, max] of quantized samples; all zero = no sample yet
/// (so a zero accumulator is the identity of the merge). Adding and merging are commutative and
/// associative: the result does not depend on the order of samples or partial accumulators.
inline constexpr std::size_t sample_stats_cells = 4;
inline void sample_stats_add(Exact* a, Exact q) {
    if (a[0] == 0) {
        a[2] = a[3] = q;
    } else {
        a[2] = q < a[2] ? q : a[2];
        a[3] = q > a[3] ? q : a[3];
    }
    a[0] += 1;
    a[1] += q;
}
inline void sample_stats_merge(Exact* into, const Exact* from) {
    if (from[0] == 0) return;
    if (into[0] == 0) {
        into[2] = from[2];
        into[3] = from[3];
    } else {
        into[2] = from[2] < into[2] ? from[2] : into[2];
        into[3] = from[3] > into[3] ? from[3] : into[3];
    }
    into[0] += from[0];
    into[1] += from[1];
}

/// Appends plain values to a byte buffer (memcpy; no alignment assumptions).
class ByteWriter {
public:
    template <class T> void put(const T& v) {
        const auto at = m_buf.size();
        m_buf.resize(at + sizeof(T));
        std::memcpy(m_buf.data() + at, &v, sizeof(T));
    }
    template <class T> void put_span(std::span<const T> v) {
        put<std::uint64_t>(v.size());
        const auto at = m_buf.size();
        m_buf.resize(at + v.size_bytes());
        if (!v.empty()) std::memcpy(m_buf.data() + at, v.data(), v.size_bytes());
    }
    void put_bytes(std::span<const std::byte> b) { put_span<std::byte>(b); }
    void put_string(const std::string& s) {
        put_span<std::byte>(std::as_bytes(std::span<const char>(s.data(), s.size())));
    }
    std::vector<std::byte>& buffer() { return m_buf; }
    std::vector<std::byte> take() { return std::move(m_buf); }

private:
    std::vector<std::byte> m_buf;
};

/// Reads what ByteWriter wrote; a truncated or corrupt buffer throws InputError naming `what`.
class ByteReader {
public:
    ByteReader(std::span<const std::byte> buf, std::string what)
        : m_buf(buf)
        , m_what(std::move(what)) {}
    template <class T> T get() {
        need(sizeof(T));
        T v;
        std::memcpy(&v, m_buf.data() + m_at, sizeof(T));
        m_at += sizeof(T);
        return v;
    }
    template <class T> std::vector<T> get_vector() {
        const auto n = get<std::uint64_t>();
        if (n > (m_buf.size() - m_at) / sizeof(T)) corrupt();
        std::vector<T> v(n);
        if (n > 0) std::memcpy(v.data(), m_buf.data() + m_at, n * sizeof(T));
        m_at += n * sizeof(T);
        return v;
    }
    std::string get_string() {
        auto b = get_vector<char>();
        return {b.begin(), b.end()};
    }
    bool done() const { return m_at == m_buf.size(); }
    std::size_t offset() const { return m_at; }

private:
    void need(std::size_t n) const {
        if (n > m_buf.size() - m_at) corrupt();
    }
    [[noreturn]] void corrupt() const {
        throw InputError(m_what + ": truncated or corrupt data at byte " + std::to_string(m_at) +
                         " of " + std::to_string(m_buf.size()));
    }
    std::span<const std::byte> m_buf;
    std::size_t m_at = 0;
    std::string m_what;
};

} // namespace pyrobed::insitu

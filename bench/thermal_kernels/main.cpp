// Micro-benchmark of the heat-transfer pair kernels: ns per call of pfp_conductance and of
// contact_conductance (with its contact_radius and soft_spring_distance, as the pair loop
// calls them) over tables of sand / sand-cellulose pairs: spread from 2 % overlap to the lens
// edge (the PFP neighbours), and all overlapping (the contacts). The loops are throughput
// loops the compiler may vectorise (no data dependence between pairs), as the pair loop can.
// Not a test; run by hand:
//   cmake --build build --target bench_thermal_kernels &&
//   build/bench/thermal_kernels/bench_thermal_kernels
#include "thermal/heat_laws.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <vector>

using namespace pyrobed::thermal;

namespace {
struct Pair {
    double r_i, r_j, l;
};

template <class Kernel>
double ns_per_call(const std::vector<Pair>& pairs, Kernel kernel, double& sink) {
    constexpr int repeats = 7;
    constexpr int sweeps = 200;
    std::vector<double> times;
    for (int rep = 0; rep < repeats; ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        double sum = 0.0;
        for (int s = 0; s < sweeps; ++s)
            for (const Pair& p : pairs) sum += kernel(p);
        const auto t1 = std::chrono::steady_clock::now();
        sink += sum;
        times.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() /
                        (double(sweeps) * double(pairs.size())));
    }
    std::sort(times.begin(), times.end());
    return times[repeats / 2]; // median
}
} // namespace

int main() {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    std::vector<Pair> pairs(4096);
    for (std::size_t n = 0; n < pairs.size(); ++n) {
        const double r_i = 260e-6;
        const double r_j = n % 2 ? 260e-6 : 200e-6;
        const double rl = std::min(r_i, r_j);
        const double reach = pfp_range(r_i, r_j, 1.04) - (r_i + r_j);
        pairs[n] = {r_i, r_j, r_i + r_j - 0.02 * rl + unit(rng) * (0.02 * rl + reach)};
    }
    // the same radii, every pair overlapping (0 to 2 % of the smaller radius)
    std::vector<Pair> touching = pairs;
    for (Pair& p : touching)
        p.l = p.r_i + p.r_j - 0.02 * std::min(p.r_i, p.r_j) * (0.01 + 0.99 * unit(rng));
    const double e_star = effective_youngs_modulus(5e9, 0.3, 2e7, 0.3);
    double sink = 0.0;
    const double t_pfp = ns_per_call(
        pairs, [](const Pair& p) { return pfp_conductance(p.r_i, p.r_j, p.l, 0.05, 1.04, 1e-6); },
        sink);
    const double t_pfp_touching = ns_per_call(
        touching,
        [](const Pair& p) { return pfp_conductance(p.r_i, p.r_j, p.l, 0.05, 1.04, 1e-6); }, sink);
    const double t_contact = ns_per_call(
        touching,
        [e_star](const Pair& p) {
            const double l_corr = soft_spring_distance(p.r_i, p.r_j, p.l, 1600.0, e_star);
            return contact_conductance(1.0, 0.1, contact_radius(p.r_i, p.r_j, l_corr));
        },
        sink);
    const double t_contact_only = ns_per_call(
        touching,
        [](const Pair& p) {
            return contact_conductance(1.0, 0.1, contact_radius(p.r_i, p.r_j, p.l));
        },
        sink);
    std::printf("pairs %zu (half sand-sand 260/260 um, half sand-cellulose 260/200 um, l from 2 %% "
                "overlap to the lens edge), median of 7 x 200 sweeps\n",
                pairs.size());
    std::printf("pfp_conductance                                        %6.1f ns/call\n", t_pfp);
    std::printf("pfp_conductance, every pair overlapping                %6.1f ns/call\n",
                t_pfp_touching);
    std::printf("overlapping pairs: soft_spring_distance + contact_radius + contact_conductance\n");
    std::printf("                                                       %6.1f ns/call\n",
                t_contact);
    std::printf("overlapping pairs: contact_radius + contact_conductance %5.1f ns/call\n",
                t_contact_only);
    std::printf("(checksum %.17g)\n", sink);
    return 0;
}

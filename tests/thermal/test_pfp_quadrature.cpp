// pfp_conductance against the independent quadrature of pfp_reference.py (scipy quad over r,
// the kink at the s_min radius as a break point). The table is written by the ctest fixture
// thermal_pfp_reference into the build tree and named by PYROBED_PFP_TABLE; hidden tag, so
// a plain run of test_thermal does not need it.
//
// Tolerance 1e-6 relative (the brief's requirement for the whole range, touching, overlap,
// lens edge, r_i = r_j and r_i/r_j = 1 ± 1e-9): the script asserts quad's error estimate
// <= 1e-11 relative, far below; the closed form itself is observed at ~1e-10 or better
// (printed below), so the check can fail by a wrong term of any size above 1e-6.
#include "thermal/heat_laws.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

using namespace pyrobed::thermal;

TEST_CASE("PFP closed form equals the quadrature of the Rong-Horio integral",
          "[.][pfp_quadrature][verification]") {
    const char* path = std::getenv("PYROBED_PFP_TABLE");
    REQUIRE(path != nullptr);
    std::ifstream in(path);
    REQUIRE(in.good());
    int rows = 0, checked = 0, zero_rows = 0;
    double worst = 0.0;
    std::string line;
    while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        double r_i = 0, r_j = 0, l = 0, s_min = 0, lens = 0, reference = 0;
        fields >> r_i >> r_j >> l >> s_min >> lens >> reference;
        REQUIRE(!fields.fail());
        ++rows;
        const double g = pfp_conductance(r_i, r_j, l, 1.0, lens, s_min);
        if (reference == 0.0) {
            CHECK(g == 0.0);
            ++zero_rows;
        } else {
            const double rel = std::abs(g - reference) / reference;
            worst = std::max(worst, rel);
            INFO("r_i " << r_i << " r_j " << r_j << " l " << l << " s_min " << s_min << " G " << g
                        << " reference " << reference);
            CHECK(rel <= 1e-6);
        }
        ++checked;
    }
    std::cout << "pfp_conductance vs quadrature: " << checked << " rows (" << zero_rows
              << " beyond the lens edge), largest relative difference " << worst << '\n';
    REQUIRE(rows >= 50);
    REQUIRE(checked == rows);
    REQUIRE(zero_rows > 0);
}

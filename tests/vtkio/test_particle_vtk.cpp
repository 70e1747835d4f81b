// Particle pieces and .pvtp headers: write known arrays, read them back with VTK's own readers,
// compare every value exactly (the files are lossless: raw binary + ZLib).
#include "vtk_read.hpp"
#include "vtkio/particle_vtk.hpp"

#include "base/error.hpp"

#include <vtkCellArray.h>
#include <vtkIdList.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkXMLPPolyDataReader.h>
#include <vtkXMLPolyDataReader.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

using namespace pyrobed;
using namespace pyrobed::vtkio;
using vtkio_test::values_of;
namespace fs = std::filesystem;

namespace {

// Particles of one fake rank: awkward values on purpose (ids above 2^53, negative ints, NaN-free
// doubles with all mantissa bits, denormal floats).
struct Sample {
    std::vector<double> xyz, diameter, velocity;
    std::vector<float> temperature;
    std::vector<std::int32_t> material;
    std::vector<std::int64_t> offset;
    std::vector<std::uint64_t> id;

    Sample(std::size_t n, int seed) {
        for (std::size_t i = 0; i < n; ++i) {
            const double s = static_cast<double>(seed) + static_cast<double>(i);
            for (int c = 0; c < 3; ++c) {
                xyz.push_back(s / 3.0 + c * 1e-17 + 0.1 * c);
                velocity.push_back(-s / 7.0 + c);
            }
            diameter.push_back(1e-3 * (1.0 + s / 11.0));
            temperature.push_back(i == 0 ? std::numeric_limits<float>::denorm_min()
                                         : 300.0f + static_cast<float>(s) / 3.0f);
            material.push_back(static_cast<std::int32_t>(i % 3) - 1);
            offset.push_back(-(std::int64_t{1} << 40) + static_cast<std::int64_t>(s));
            id.push_back((std::uint64_t{1} << 63) + 1000 * static_cast<std::uint64_t>(seed) + i);
        }
    }
    ParticlePiece piece() const {
        return {xyz,
                {{"id", 1, std::span<const std::uint64_t>(id)},
                 {"material", 1, std::span<const std::int32_t>(material)},
                 {"diameter", 1, std::span<const double>(diameter)},
                 {"velocity", 3, std::span<const double>(velocity)},
                 {"temperature", 1, std::span<const float>(temperature)},
                 {"offset", 1, std::span<const std::int64_t>(offset)}}};
    }
};

fs::path out_dir(const std::string& name) {
    const fs::path dir = fs::path("vtkio_unit_out") / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void check_poly(vtkPolyData* poly, const Sample& s) {
    const std::size_t n = s.diameter.size();
    REQUIRE(poly != nullptr);
    REQUIRE(static_cast<std::size_t>(poly->GetNumberOfPoints()) == n);
    if (n > 0) CHECK(values_of<double>(poly->GetPoints()->GetData(), 3) == s.xyz);
    vtkPointData* pd = poly->GetPointData();
    CHECK(pd->GetNumberOfArrays() == 6);
    CHECK(values_of<std::uint64_t>(pd->GetArray("id"), 1) == s.id);
    CHECK(values_of<std::int32_t>(pd->GetArray("material"), 1) == s.material);
    CHECK(values_of<double>(pd->GetArray("diameter"), 1) == s.diameter);
    CHECK(values_of<double>(pd->GetArray("velocity"), 3) == s.velocity);
    CHECK(values_of<std::int64_t>(pd->GetArray("offset"), 1) == s.offset);
    const auto t = values_of<float>(pd->GetArray("temperature"), 1);
    REQUIRE(t.size() == s.temperature.size());
    for (std::size_t i = 0; i < t.size(); ++i)
        CHECK(std::memcmp(&t[i], &s.temperature[i], sizeof(float)) == 0);
    // One vertex cell per particle, cell i holding point i.
    REQUIRE(static_cast<std::size_t>(poly->GetVerts()->GetNumberOfCells()) == n);
    CHECK(poly->GetNumberOfCells() == poly->GetVerts()->GetNumberOfCells());
    vtkNew<vtkIdList> ids;
    for (vtkIdType c = 0; c < static_cast<vtkIdType>(n); ++c) {
        poly->GetCellPoints(c, ids);
        REQUIRE(ids->GetNumberOfIds() == 1);
        CHECK(ids->GetId(0) == c);
    }
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::ostringstream os;
    os << in.rdbuf();
    return os.str();
}

} // namespace

TEST_CASE("particle piece round trip through vtkXMLPolyDataReader", "[unit]") {
    const fs::path dir = out_dir("piece");
    for (const std::size_t n : {std::size_t{5}, std::size_t{0}, std::size_t{1000}}) {
        const Sample s(n, 7);
        const std::string path = (dir / ("p" + std::to_string(n) + ".vtp")).string();
        write_particle_piece(path, s.piece());
        CHECK_FALSE(fs::exists(path + ".tmp"));

        const std::string text = slurp(path);
        CHECK(text.find("vtkZLibDataCompressor") != std::string::npos);
        CHECK(text.find("format=\"appended\"") != std::string::npos);
        CHECK(text.find("encoding=\"raw\"") != std::string::npos);

        vtkNew<vtkXMLPolyDataReader> reader;
        reader->SetFileName(path.c_str());
        reader->Update();
        CHECK(reader->GetErrorCode() == 0);
        check_poly(reader->GetOutput(), s);
    }
}

TEST_CASE("the piece directory is created, and existing pieces are replaced", "[unit]") {
    const fs::path dir = out_dir("layout");
    const std::string path = particle_piece_path(dir.string(), 1200, 3);
    CHECK(path == (dir / "particles_000000001200/piece_0003.vtp").string());
    CHECK(particle_pvtp_path(dir.string(), 1200) == (dir / "particles_000000001200.pvtp").string());
    CHECK(particle_piece_sources(5, 2) ==
          std::vector<std::string>{"particles_000000000005/piece_0000.vtp",
                                   "particles_000000000005/piece_0001.vtp"});
    CHECK(step_tag(123456789012) == "123456789012");
    CHECK_THROWS_AS(step_tag(-1), InputError);

    write_particle_piece(path, Sample(4, 1).piece());
    const Sample second(2, 9);
    write_particle_piece(path, second.piece());
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(path.c_str());
    reader->Update();
    check_poly(reader->GetOutput(), second);
}

TEST_CASE("pvtp header joins pieces (including an empty one) in order", "[unit]") {
    const fs::path dir = out_dir("pvtp");
    const std::int64_t step = 42;
    const std::vector<Sample> ranks{Sample(5, 0), Sample(0, 100), Sample(7, 200), Sample(1, 300)};
    for (std::size_t k = 0; k < ranks.size(); ++k)
        write_particle_piece(particle_piece_path(dir.string(), step, static_cast<int>(k)),
                             ranks[k].piece());
    const std::string pvtp = particle_pvtp_path(dir.string(), step);
    // Declarations come from any rank's piece, an empty one included (types survive).
    write_particle_pvtp(pvtp, particle_piece_sources(step, static_cast<int>(ranks.size())),
                        declarations(ranks[1].piece().fields));
    CHECK_FALSE(fs::exists(pvtp + ".tmp"));

    Sample all(0, 0);
    for (const Sample& s : ranks) {
        all.xyz.insert(all.xyz.end(), s.xyz.begin(), s.xyz.end());
        all.diameter.insert(all.diameter.end(), s.diameter.begin(), s.diameter.end());
        all.velocity.insert(all.velocity.end(), s.velocity.begin(), s.velocity.end());
        all.temperature.insert(all.temperature.end(), s.temperature.begin(), s.temperature.end());
        all.material.insert(all.material.end(), s.material.begin(), s.material.end());
        all.offset.insert(all.offset.end(), s.offset.begin(), s.offset.end());
        all.id.insert(all.id.end(), s.id.begin(), s.id.end());
    }
    vtkNew<vtkXMLPPolyDataReader> reader;
    reader->SetFileName(pvtp.c_str());
    reader->Update();
    CHECK(reader->GetErrorCode() == 0);
    CHECK(reader->GetNumberOfPieces() == 4);
    check_poly(reader->GetOutput(), all);

    const std::string text = slurp(pvtp);
    CHECK(text.find("<PDataArray type=\"UInt64\" Name=\"id\" NumberOfComponents=\"1\"/>") !=
          std::string::npos);
    CHECK(text.find("<PDataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\"/>") !=
          std::string::npos);
    CHECK(text.find("<Piece Source=\"particles_000000000042/piece_0001.vtp\"/>") !=
          std::string::npos);
}

TEST_CASE("inconsistent particle input is rejected with a clear message", "[unit]") {
    const fs::path dir = out_dir("bad");
    const std::string path = (dir / "bad.vtp").string();
    const std::vector<double> xyz(15, 0.0), d5(5, 1.0), d4(4, 1.0), v14(14, 0.0);
    const auto d = std::span<const double>(d5);

    CHECK_THROWS_WITH(write_particle_piece(path, {std::span(xyz).first(14), {}}),
                      Catch::Contains("14 position values, not a multiple of 3"));
    CHECK_THROWS_AS(write_particle_piece(path, {std::span(xyz).first(14), {}}), InputError);
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"diameter", 1, std::span(d4)}}}),
                      Catch::Contains("field 'diameter' has 4 values, expected 1 components x 5 "
                                      "tuples = 5"));
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"velocity", 3, std::span(v14)}}}),
                      Catch::Contains("field 'velocity' has 14 values, expected 3 components x 5 "
                                      "tuples = 15"));
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"d", 1, d}, {"d", 1, d}}}),
                      Catch::Contains("field 'd' appears twice"));
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"d", 0, d}}}),
                      Catch::Contains("field 'd' has 0 components"));
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"", 1, d}}}),
                      Catch::Contains("empty name"));
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"Points", 1, d}}}),
                      Catch::Contains("reserved"));
    CHECK_THROWS_WITH(write_particle_piece(path, {xyz, {{"d", 0, d}}}),
                      Catch::Contains("VTK particle piece " + path)); // names the file
    CHECK_FALSE(fs::exists(path)); // nothing written by the rejected calls
    CHECK_THROWS_AS(
        write_particle_pvtp((dir / "h.pvtp").string(), {"a.vtp"}, {{"d", FieldType::float64, 0}}),
        InputError);

    // Unwritable location: a path below a regular file.
    std::ofstream(dir / "file.txt") << "x";
    CHECK_THROWS_AS(write_particle_piece((dir / "file.txt" / "p.vtp").string(), {xyz, {}}),
                    std::runtime_error);
}

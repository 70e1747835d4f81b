#include "service/gas_vtk.hpp"

#include "base/log.hpp"
#include "base/mpi_env.hpp"
#include "vtkio/grid_vtk.hpp"
#include "vtkio/pvd_series.hpp"

#include <filesystem>

namespace pyrobed::service {

void write_gas_vtk(const std::string& vtk_dir, std::int64_t step, double time,
                   const simulation::GasPhase& gas, MPI_Comm comm) {
    const auto& layout = gas.layout();
    const auto& geom = layout.geometry();
    const grid::CellBox& box = layout.owned_cells();
    const auto& st = gas.state();
    const std::size_t n = static_cast<std::size_t>(box.cells());
    std::vector<double> eps(n), p(n), rho(n), u(3 * n), temperature(st.thermal() ? n : 0);
    const fluid::SpeciesTransport* species = gas.solver().species();
    const std::size_t ns = species ? n : 0;
    std::vector<double> y_tar(ns), y_gas(ns), cracking(ns);
    std::size_t q = 0;
    grid::Field::for_each(box, [&](int i, int j, int k) {
        if (st.thermal()) temperature[q] = st.temperature(i, j, k);
        if (species) {
            y_tar[q] = species->mass_fraction(st, 0)(i, j, k);
            y_gas[q] = species->mass_fraction(st, 1)(i, j, k);
            cracking[q] = species->cracking_rate()(i, j, k);
        }
        eps[q] = st.eps_f(i, j, k);
        p[q] = st.p(i, j, k);
        rho[q] = st.rho_f(i, j, k);
        u[3 * q] = 0.5 * (st.u[0](i, j, k) + st.u[0](i + 1, j, k));
        u[3 * q + 1] = 0.5 * (st.u[1](i, j, k) + st.u[1](i, j + 1, k));
        u[3 * q + 2] = 0.5 * (st.u[2](i, j, k) + st.u[2](i, j, k + 1));
        ++q;
    });
    vtkio::GridPiece piece;
    std::array<std::vector<double>, 3> coords;
    for (int d = 0; d < 3; ++d) {
        const auto ud = static_cast<std::size_t>(d);
        piece.extent[2 * ud] = box.lo[ud];
        piece.extent[2 * ud + 1] = box.hi[ud];
        for (int f = box.lo[ud]; f <= box.hi[ud]; ++f) coords[ud].push_back(geom.face(d, f));
        piece.coords[ud] = coords[ud];
    }
    piece.cell_fields = {{"eps_f", 1, std::span<const double>(eps)},
                         {"pressure", 1, std::span<const double>(p)},
                         {"density", 1, std::span<const double>(rho)},
                         {"velocity", 3, std::span<const double>(u)}};
    if (st.thermal())
        piece.cell_fields.push_back({"temperature", 1, std::span<const double>(temperature)});
    if (species) { // gas species: mass fractions and the tar cracking rate (kg/m³/s)
        piece.cell_fields.push_back({"Y_tar", 1, std::span<const double>(y_tar)});
        piece.cell_fields.push_back({"Y_gas", 1, std::span<const double>(y_gas)});
        piece.cell_fields.push_back({"tar_cracking", 1, std::span<const double>(cracking)});
    }
    const int rank = comm_rank(comm), size = comm_size(comm);
    // a failed write (disk full) is a warning, agreed by every rank before the next collective
    std::string problem;
    try {
        vtkio::write_grid_piece(vtkio::grid_piece_path(vtk_dir, step, rank), piece);
    } catch (const std::exception& e) {
        problem = e.what();
    }
    int ok = problem.empty() ? 1 : 0;
    MPI_Allreduce(MPI_IN_PLACE, &ok, 1, MPI_INT, MPI_MIN, comm);
    if (!ok) {
        if (!problem.empty())
            log::warn_local("gas VTK of step " + std::to_string(step) + ": " + problem);
        return;
    }
    std::vector<int> extents(6 * static_cast<std::size_t>(size));
    MPI_Gather(piece.extent.data(), 6, MPI_INT, extents.data(), 6, MPI_INT, 0, comm);
    if (rank == 0) try {
            std::vector<vtkio::GridPieceRef> refs;
            for (int r = 0; r < size; ++r) {
                vtkio::Extent e{};
                for (int c = 0; c < 6; ++c)
                    e[static_cast<std::size_t>(c)] =
                        extents[6 * static_cast<std::size_t>(r) + static_cast<std::size_t>(c)];
                refs.push_back({vtkio::grid_piece_source(step, r), e});
            }
            const vtkio::Extent whole{0, geom.n[0], 0, geom.n[1], 0, geom.n[2]};
            const std::string pvtr = vtkio::grid_pvtr_path(vtk_dir, step);
            vtkio::write_grid_pvtr(pvtr, whole, refs, vtkio::declarations(piece.cell_fields));
            vtkio::PvdSeries series(vtk_dir + "/fluid.pvd");
            series.add(time, std::filesystem::path(pvtr).lexically_relative(vtk_dir).string());
        } catch (const std::exception& e) {
            log::warn_local("gas VTK of step " + std::to_string(step) + ": " + e.what());
        }
}

void truncate_gas_series(const std::string& vtk_dir, double time) {
    if (!std::filesystem::exists(vtk_dir + "/fluid.pvd")) return;
    vtkio::PvdSeries series(vtk_dir + "/fluid.pvd");
    series.truncate_after(time);
}

} // namespace pyrobed::service

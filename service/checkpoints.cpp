#include "service/checkpoints.hpp"

#include "base/mpi_env.hpp"
#include "checkpoint/rotation.hpp"

#include <mpi.h>

namespace pyrobed::service {

CheckpointWrite write_checkpoint(const std::filesystem::path& dir, std::int64_t step, double time,
                                 const StateRegistry& registry, const std::string& case_toml,
                                 int keep, MPI_Comm comm) {
    const double t0 = MPI_Wtime();
    if (comm_rank(comm) == 0) std::filesystem::create_directories(dir);
    MPI_Barrier(comm);
    CheckpointWrite out;
    out.path = checkpoint::checkpoint_path(dir, step);
    {
        checkpoint::Writer w(out.path.string(), comm, PYROBED_VERSION);
        w.attribute("/", "step", step);
        w.attribute("/", "time", time);
        w.attribute("/", "sim_ranks", comm_size(comm));
        w.attribute("/", "sections", [&] {
            std::string s;
            for (const auto& n : registry.names()) s += (s.empty() ? "" : " ") + n;
            return s;
        }());
        w.write_text("case/toml", case_toml);
        registry.save(w);
        w.commit();
    }
    out.removed = checkpoint::prune(dir, keep, comm);
    out.seconds = MPI_Wtime() - t0;
    std::error_code ec;
    out.bytes = std::filesystem::file_size(out.path, ec);
    return out;
}

void read_checkpoint(const std::filesystem::path& file, const StateRegistry& registry,
                     MPI_Comm comm) {
    checkpoint::Reader r(file.string(), comm);
    LoadContext ctx;
    ctx.writer_sim_ranks = static_cast<int>(r.attribute_int64("/", "sim_ranks"));
    ctx.sim_rank = comm_rank(comm);
    ctx.sim_size = comm_size(comm);
    registry.load(r, ctx);
}

std::string checkpoint_case_text(const std::filesystem::path& file, MPI_Comm comm) {
    checkpoint::Reader r(file.string(), comm);
    return r.read_text("case/toml");
}

} // namespace pyrobed::service

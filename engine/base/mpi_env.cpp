#include "base/mpi_env.hpp"

#include "base/error.hpp"

namespace pyrobed {

MpiSession::MpiSession(int* argc, char*** argv) {
    int provided = 0;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
}

MpiSession::~MpiSession() {
    int finalized = 0;
    MPI_Finalized(&finalized);
    if (!finalized) MPI_Finalize();
}

int comm_rank(MPI_Comm c) {
    int r = 0;
    MPI_Comm_rank(c, &r);
    return r;
}

int comm_size(MPI_Comm c) {
    int s = 0;
    MPI_Comm_size(c, &s);
    return s;
}

Comms split_world(int analysis_ranks) {
    Comms c;
    c.world_rank = comm_rank(MPI_COMM_WORLD);
    c.world_size = comm_size(MPI_COMM_WORLD);
    if (analysis_ranks < 0 || analysis_ranks >= c.world_size)
        throw InputError("--analysis-ranks " + std::to_string(analysis_ranks) +
                         " is out of range: the job has " + std::to_string(c.world_size) +
                         " ranks, allowed [0, " + std::to_string(c.world_size - 1) + "]");
    c.analysis_ranks = analysis_ranks;
    const int n_sim = c.world_size - analysis_ranks;
    const bool sim = c.world_rank < n_sim;
    MPI_Comm local = MPI_COMM_NULL;
    MPI_Comm_split(MPI_COMM_WORLD, sim ? 0 : 1, c.world_rank, &local);
    if (sim) {
        c.sim = local;
        c.sim_rank = comm_rank(local);
        c.sim_size = comm_size(local);
    } else {
        c.analysis = local;
    }
    if (analysis_ranks > 0) {
        // leaders: world rank 0 (simulation) and world rank n_sim (analysis)
        const int remote_leader = sim ? n_sim : 0;
        MPI_Intercomm_create(local, 0, MPI_COMM_WORLD, remote_leader, 7001, &c.inter);
    }
    return c;
}

void free_comms(Comms& c) {
    if (c.inter != MPI_COMM_NULL) MPI_Comm_free(&c.inter);
    if (c.sim != MPI_COMM_NULL) MPI_Comm_free(&c.sim);
    if (c.analysis != MPI_COMM_NULL) MPI_Comm_free(&c.analysis);
}

} // namespace pyrobed

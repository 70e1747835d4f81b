#pragma once
// The process model (ARCHITECTURE.md §1): MPI_COMM_WORLD split into simulation ranks (the first
// P - K) and analysis ranks (the last K), joined by an intercommunicator when K > 0.
#include <mpi.h>

#include <string>

namespace pyrobed {

/// RAII MPI_Init / MPI_Finalize (with MPI_THREAD_FUNNELED).
class MpiSession {
public:
    MpiSession(int* argc, char*** argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
};

struct Comms {
    MPI_Comm world = MPI_COMM_WORLD;
    MPI_Comm sim = MPI_COMM_NULL;      // simulation ranks (valid on simulation ranks)
    MPI_Comm analysis = MPI_COMM_NULL; // analysis ranks (valid on analysis ranks)
    MPI_Comm inter = MPI_COMM_NULL;    // simulation <-> analysis intercommunicator (K > 0)
    int world_rank = 0, world_size = 1;
    int sim_rank = -1, sim_size = 0; // on simulation ranks
    int analysis_ranks = 0;          // K
    bool is_simulation() const { return sim != MPI_COMM_NULL; }
};

/// Split the world; K must leave at least one simulation rank (InputError otherwise).
Comms split_world(int analysis_ranks);
void free_comms(Comms& c);

int comm_rank(MPI_Comm c);
int comm_size(MPI_Comm c);

} // namespace pyrobed

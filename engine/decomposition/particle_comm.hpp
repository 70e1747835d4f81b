#pragma once
// Particle communication as "plan, then apply" (Cabana style).
//  - migrate(): every owned particle goes to the rank that owns its position (all-to-all plan).
//  - GhostPlan::build(): staged exchange along x, then y, then z (ghosts of earlier stages are
//    forwarded, so edge and corner neighbours are covered); periodic images get shifted positions.
//  - GhostPlan::update(): replays the plan for the fields that change every step.
// Invariant: ghost ranges are valid between GhostPlan::build() and the next migrate().
#include "decomposition/decomposition.hpp"
#include "particles/particle_store.hpp"

#include <mpi.h>

#include <cstdint>
#include <cstring>
#include <type_traits>
#include <vector>

namespace pyrobed::decomposition {

/// All-to-all exchange of trivially copyable items; dest[i] is the rank of item i (may be self).
/// Received items are ordered by source rank, then by send order (deterministic).
template <class T>
std::vector<T> exchange(MPI_Comm comm, const std::vector<T>& items, const std::vector<int>& dest);

/// Move owned particles to the ranks `dest` (one per owned particle). Ghosts are dropped.
void migrate(particles::ParticleStore& p, const std::vector<int>& dest, MPI_Comm comm);

class GhostPlan {
public:
    /// Ghosts of every particle within `range` of this block's faces (range >= largest
    /// r_i + r_j + skin). Clears existing ghosts first.
    void build(particles::ParticleStore& p, const Decomposition& dec, double range);
    /// Refresh positions, velocities, angular velocities (GhostMode::every_step fields), and
    /// with `changed` the GhostMode::when_changed fields too, in the same messages.
    void update(particles::ParticleStore& p, bool changed = false) const;
    std::size_t ghosts() const { return m_ghosts; }

private:
    struct Swap {
        int send_to = -1, recv_from = -1;
        std::vector<std::int32_t> send_index;
        std::size_t recv_first = 0, recv_count = 0;
        Vec3 recv_shift{}; // added to received positions
    };
    enum class Fields { at_build, every_step, every_step_and_changed };
    void apply(particles::ParticleStore& p, const Swap& s, Fields fields) const;
    std::vector<Swap> m_swaps;
    MPI_Comm m_comm = MPI_COMM_NULL;
    int m_rank = 0;
    std::size_t m_ghosts = 0;
};

// ---- implementation of exchange ----
template <class T>
std::vector<T> exchange(MPI_Comm comm, const std::vector<T>& items, const std::vector<int>& dest) {
    static_assert(std::is_trivially_copyable_v<T>);
    int size = 1;
    MPI_Comm_size(comm, &size);
    std::vector<int> send_counts(static_cast<std::size_t>(size), 0), recv_counts(send_counts);
    for (int r : dest) ++send_counts[static_cast<std::size_t>(r)];
    MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm);
    std::vector<int> sdisp(send_counts.size() + 1, 0), rdisp(send_counts.size() + 1, 0);
    for (std::size_t r = 0; r < send_counts.size(); ++r) {
        sdisp[r + 1] = sdisp[r] + send_counts[r];
        rdisp[r + 1] = rdisp[r] + recv_counts[r];
    }
    std::vector<T> sendbuf(items.size());
    {
        std::vector<int> fill(sdisp.begin(), sdisp.end() - 1);
        for (std::size_t i = 0; i < items.size(); ++i)
            sendbuf[static_cast<std::size_t>(fill[static_cast<std::size_t>(dest[i])]++)] = items[i];
    }
    std::vector<T> out(static_cast<std::size_t>(rdisp.back()));
    MPI_Datatype type;
    MPI_Type_contiguous(static_cast<int>(sizeof(T)), MPI_BYTE, &type);
    MPI_Type_commit(&type);
    MPI_Alltoallv(sendbuf.data(), send_counts.data(), sdisp.data(), type, out.data(),
                  recv_counts.data(), rdisp.data(), type, comm);
    MPI_Type_free(&type);
    return out;
}

} // namespace pyrobed::decomposition

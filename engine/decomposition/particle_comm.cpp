#include "decomposition/particle_comm.hpp"

#include "base/error.hpp"

namespace pyrobed::decomposition {

using particles::ParticleStore;

void migrate(ParticleStore& p, const std::vector<int>& dest, MPI_Comm comm) {
    PYROBED_VERIFY(dest.size() == p.n_owned(), "one destination per owned particle");
    int size = 1, rank = 0;
    MPI_Comm_size(comm, &size);
    MPI_Comm_rank(comm, &rank);
    p.clear_ghosts();
    const std::size_t rec = p.record_bytes(particles::migrating);

    // plan: per destination the list of leaving particles (staying ones are not copied)
    std::vector<std::vector<std::int32_t>> leaving(static_cast<std::size_t>(size));
    std::vector<char> keep(p.n_owned(), 1);
    for (std::size_t i = 0; i < dest.size(); ++i) {
        if (dest[i] == rank) continue;
        leaving[static_cast<std::size_t>(dest[i])].push_back(static_cast<std::int32_t>(i));
        keep[i] = 0;
    }
    std::vector<int> send_counts(static_cast<std::size_t>(size)), recv_counts(send_counts.size());
    std::vector<char> sendbuf;
    std::vector<int> sdisp(send_counts.size() + 1, 0);
    for (int r = 0; r < size; ++r) {
        const auto& l = leaving[static_cast<std::size_t>(r)];
        p.pack(particles::migrating, l, sendbuf);
        send_counts[static_cast<std::size_t>(r)] = static_cast<int>(l.size() * rec);
        sdisp[static_cast<std::size_t>(r) + 1] = static_cast<int>(sendbuf.size());
    }
    MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm);
    std::vector<int> rdisp(send_counts.size() + 1, 0);
    for (std::size_t r = 0; r < recv_counts.size(); ++r) rdisp[r + 1] = rdisp[r] + recv_counts[r];
    std::vector<char> recvbuf(static_cast<std::size_t>(rdisp.back()));
    MPI_Alltoallv(sendbuf.data(), send_counts.data(), sdisp.data(), MPI_BYTE, recvbuf.data(),
                  recv_counts.data(), rdisp.data(), MPI_BYTE, comm);

    p.compact_owned(keep);
    std::size_t first = p.n_owned();
    for (int r = 0; r < size; ++r) {
        const std::size_t bytes =
            static_cast<std::size_t>(recv_counts[static_cast<std::size_t>(r)]);
        if (bytes == 0) continue;
        const std::size_t count = bytes / rec;
        p.resize(first + count);
        p.unpack(particles::migrating, recvbuf.data() + rdisp[static_cast<std::size_t>(r)], count,
                 first);
        first += count;
    }
    p.set_owned(first);
}

void GhostPlan::build(ParticleStore& p, const Decomposition& dec, double range) {
    m_comm = dec.comm();
    m_rank = dec.rank();
    p.clear_ghosts();
    m_swaps.clear();
    const Vec3 blo = dec.block_lo(), bhi = dec.block_hi();
    const Vec3 dlo = dec.domain_lo(), dhi = dec.domain_hi();
    for (int d = 0; d < 3; ++d) {
        const std::size_t candidates = p.n_local(); // owned + ghosts of earlier axes
        for (int dir : {-1, +1}) {
            const int to = dec.neighbor(d, dir);
            const int from = dec.neighbor(d, -dir);
            if (to < 0 && from < 0) continue;
            Swap s;
            s.send_to = to;
            s.recv_from = from;
            if (to >= 0) {
                for (std::size_t i = 0; i < candidates; ++i) {
                    const double c = p.x[i][d];
                    if (dir < 0 ? c < blo[d] + range : c >= bhi[d] - range)
                        s.send_index.push_back(static_cast<std::int32_t>(i));
                }
            }
            // Received particles come from `from`, which sent them in direction dir. When that
            // hop crossed the periodic face (this block is at the axis end facing `from`), the
            // images appear shifted by +L (dir = -1) or -L (dir = +1).
            const int c = dec.coords()[static_cast<std::size_t>(d)];
            const int last = dec.dims()[static_cast<std::size_t>(d)] - 1;
            const bool wrapped = dir < 0 ? c == last : c == 0;
            if (from >= 0 && wrapped) {
                const double L = dhi[d] - dlo[d];
                s.recv_shift[d] = dir < 0 ? L : -L;
            }
            // counts
            int nsend = static_cast<int>(s.send_index.size()), nrecv = 0;
            if (to == m_rank && from == m_rank) {
                nrecv = nsend;
            } else {
                MPI_Sendrecv(&nsend, to >= 0 ? 1 : 0, MPI_INT, to >= 0 ? to : MPI_PROC_NULL, 11,
                             &nrecv, from >= 0 ? 1 : 0, MPI_INT, from >= 0 ? from : MPI_PROC_NULL,
                             11, m_comm, MPI_STATUS_IGNORE);
            }
            s.recv_first = p.n_local();
            s.recv_count = static_cast<std::size_t>(from >= 0 ? nrecv : 0);
            p.resize(s.recv_first + s.recv_count);
            apply(p, s, Fields::at_build);
            m_swaps.push_back(std::move(s));
        }
    }
    m_ghosts = p.n_ghost();
}

void GhostPlan::apply(ParticleStore& p, const Swap& s, Fields fields) const {
    std::vector<char> sendbuf, recvbuf;
    auto sel = [fields](const particles::FieldInfo& f) {
        switch (fields) {
        case Fields::every_step:
            return particles::ghost_every_step(f);
        case Fields::every_step_and_changed:
            return particles::ghost_every_step_or_changed(f);
        default:
            return particles::ghost_at_build(f);
        }
    };
    const std::size_t rec = p.record_bytes(sel);
    p.pack(sel, s.send_index, sendbuf);
    if (s.send_to == m_rank && s.recv_from == m_rank) {
        recvbuf.swap(sendbuf);
    } else {
        recvbuf.resize(s.recv_count * rec);
        MPI_Sendrecv(sendbuf.data(), static_cast<int>(sendbuf.size()), MPI_BYTE,
                     s.send_to >= 0 ? s.send_to : MPI_PROC_NULL, 12, recvbuf.data(),
                     static_cast<int>(recvbuf.size()), MPI_BYTE,
                     s.recv_from >= 0 ? s.recv_from : MPI_PROC_NULL, 12, m_comm, MPI_STATUS_IGNORE);
    }
    p.unpack(sel, recvbuf.data(), s.recv_count, s.recv_first);
    if (s.recv_shift.x != 0 || s.recv_shift.y != 0 || s.recv_shift.z != 0)
        for (std::size_t k = 0; k < s.recv_count; ++k) p.x[s.recv_first + k] += s.recv_shift;
}

void GhostPlan::update(ParticleStore& p, bool changed) const {
    for (const auto& s : m_swaps)
        apply(p, s, changed ? Fields::every_step_and_changed : Fields::every_step);
}

} // namespace pyrobed::decomposition

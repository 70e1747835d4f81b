#include "ckpt_test_support.hpp"

#include <hdf5.h>

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace pyrobed::checkpoint::test {

int world_rank() {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
}

int world_size() {
    int s = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &s);
    return s;
}

TempDir::TempDir(MPI_Comm comm)
    : m_comm(comm) {
    static int counter = 0;
    int rank = 0;
    MPI_Comm_rank(m_comm, &rank);
    std::string name;
    if (rank == 0) {
        const auto base =
            std::filesystem::temp_directory_path() /
            ("pyrobed_ckpt_" + std::to_string(::getpid()) + "_" + std::to_string(counter));
        std::filesystem::remove_all(base);
        std::filesystem::create_directories(base);
        name = base.string();
    }
    ++counter;
    int n = static_cast<int>(name.size());
    MPI_Bcast(&n, 1, MPI_INT, 0, m_comm);
    name.resize(static_cast<std::size_t>(n));
    MPI_Bcast(name.data(), n, MPI_CHAR, 0, m_comm);
    m_path = name;
}

TempDir::~TempDir() {
    MPI_Barrier(m_comm);
    int rank = 0;
    MPI_Comm_rank(m_comm, &rank);
    if (rank == 0) {
        std::error_code ec;
        std::filesystem::remove_all(m_path, ec);
    }
}

std::uint64_t chunk_middle_offset(const std::string& file, const std::string& dataset,
                                  unsigned chunk) {
    const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (f < 0) throw std::runtime_error("cannot open " + file);
    const hid_t d = H5Dopen2(f, dataset.c_str(), H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    hsize_t offset[2] = {0, 0};
    unsigned mask = 0;
    haddr_t addr = 0;
    hsize_t size = 0;
    const herr_t rc = H5Dget_chunk_info(d, space, chunk, offset, &mask, &addr, &size);
    H5Sclose(space);
    H5Dclose(d);
    H5Fclose(f);
    if (rc < 0 || size == 0) throw std::runtime_error("no chunk info for " + dataset);
    return addr + size / 2;
}

void flip_byte(const std::string& file, std::uint64_t offset) {
    const int fd = ::open(file.c_str(), O_RDWR);
    if (fd < 0) throw std::runtime_error("cannot open " + file);
    unsigned char b = 0;
    if (::pread(fd, &b, 1, static_cast<off_t>(offset)) != 1) throw std::runtime_error("pread");
    b ^= 0x10;
    if (::pwrite(fd, &b, 1, static_cast<off_t>(offset)) != 1) throw std::runtime_error("pwrite");
    ::close(fd);
}

} // namespace pyrobed::checkpoint::test

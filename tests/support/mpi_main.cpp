// Catch2 main with MPI initialised (every rank runs every test case; a failure on any rank
// makes the process exit non-zero).
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>
#include <mpi.h>

int main(int argc, char* argv[]) {
    MPI_Init(&argc, &argv);
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    Catch::Session session;
    if (rank != 0) session.configData().reporterName = "compact"; // quieter on other ranks
    int rc = session.applyCommandLine(argc, argv);
    if (rc == 0) rc = session.run();
    int worst = 0;
    MPI_Allreduce(&rc, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Finalize();
    return worst;
}

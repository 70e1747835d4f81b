#include "base/log.hpp"

#include <iostream>

namespace pyrobed::log {
namespace {
int g_rank = 0;
std::ofstream g_file;
} // namespace

void set_rank(int rank) {
    g_rank = rank;
}
bool is_root() {
    return g_rank == 0;
}

void open_file(const std::string& path) {
    if (g_rank != 0) return;
    g_file.open(path, std::ios::app);
}

void close_file() {
    if (g_file.is_open()) g_file.close();
}

void info(const std::string& line) {
    if (g_rank != 0) return;
    std::cout << line << '\n' << std::flush;
    if (g_file.is_open()) g_file << line << '\n' << std::flush;
}

void warn(const std::string& line) {
    info("warning: " + line);
}

void warn_local(const std::string& line) {
    if (g_rank == 0) return warn(line);
    std::cerr << "warning (rank " << g_rank << "): " << line << '\n' << std::flush;
}

void error(const std::string& line) {
    if (g_rank != 0) return;
    std::cerr << "error: " << line << '\n' << std::flush;
    if (g_file.is_open()) g_file << "error: " << line << '\n' << std::flush;
}

} // namespace pyrobed::log

#pragma once
// One logger: rank 0 of the simulation communicator writes to stdout and, once a run directory
// exists, to RUN/log.txt. Other ranks are silent (errors are reported by the caller).
#include <fstream>
#include <string>

namespace pyrobed::log {

void set_rank(int rank);                 // only rank 0 prints
void open_file(const std::string& path); // also append to this file
void close_file();
void info(const std::string& line);  // a line, newline added
void warn(const std::string& line);  // "warning: " + line
void error(const std::string& line); // "error: " + line (also to stderr)
/// A warning seen by this rank only (any rank): to stderr as "warning (rank r): " + line.
void warn_local(const std::string& line);
bool is_root();

} // namespace pyrobed::log

#pragma once
// Errors. User errors (bad case files, bad command lines) throw InputError with full context;
// numerical trouble throws NumericalError naming particle, position, step, cause and remedy;
// invariants use PYROBED_VERIFY (always on) and PYROBED_ASSERT (debug builds only).
#include <sstream>
#include <stdexcept>
#include <string>

namespace pyrobed {

/// A mistake in user input: a case file, an override, a command-line option, an input data file.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The simulation became unphysical or unstable (NaN, excessive overlap, escaped particle, ...).
class NumericalError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// A broken internal invariant: a bug in pyrobed, never a user mistake.
class InternalError : public std::logic_error {
public:
    using std::logic_error::logic_error;
};

[[noreturn]] void fail_verify(const char* expr, const char* file, int line, const std::string& msg);

} // namespace pyrobed

#define PYROBED_VERIFY(expr, msg)                                                                  \
    do {                                                                                           \
        if (!(expr)) {                                                                             \
            std::ostringstream pyrobed_verify_os_;                                                 \
            pyrobed_verify_os_ << msg;                                                             \
            ::pyrobed::fail_verify(#expr, __FILE__, __LINE__, pyrobed_verify_os_.str());           \
        }                                                                                          \
    } while (false)

#ifdef NDEBUG
#define PYROBED_ASSERT(expr, msg)                                                                  \
    do {                                                                                           \
    } while (false)
#else
#define PYROBED_ASSERT(expr, msg) PYROBED_VERIFY(expr, msg)
#endif

#include "base/error.hpp"

namespace pyrobed {

void fail_verify(const char* expr, const char* file, int line, const std::string& msg) {
    std::ostringstream os;
    os << "internal error: " << file << ":" << line << ": check '" << expr << "' failed";
    if (!msg.empty()) os << ": " << msg;
    throw InternalError(os.str());
}

} // namespace pyrobed
